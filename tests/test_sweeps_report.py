"""Sweep reports: success rates counted by hand, the worst runs first, figures written."""

from __future__ import annotations

import pytest

from flexjoint.sweeps import read_runs, spec_from_text
from flexjoint.sweeps.errors import SweepError
from flexjoint.sweeps.report import levels, success_rates, worst, write_report
from flexjoint.sweeps.store import SweepStore

TEXT = """
[sweep]
scenario = "iris-known"
duration = 1.0
settle = 0.5
[axes."model.size"]
values = [0.1, 0.2]
[axes."model.pattern"]
values = [0, 1]
"""
#: (size, pattern) -> status and tracking error, chosen by hand
OUTCOMES = {
    (0.1, 0): ("stable", 1e-6),
    (0.1, 1): ("stable", 2e-6),
    (0.2, 0): ("not settled", 3e-3),
    (0.2, 1): ("diverged at t = 0.400 s", float("nan")),
}


@pytest.fixture
def db(tmp_path):
    spec = spec_from_text(TEXT)
    path = tmp_path / "r.db"
    with SweepStore(path, spec.canonical(), spec.parameters) as store:
        for run in spec.runs():
            status, err = OUTCOMES[(run.params["model.size"], run.params["model.pattern"])]
            result = {
                "status": status,
                "max_tracking_error": err,
                "max_force_error": 0.01,
                "max_input": 5.0,
                "error": None,
            }
            store.add(run.run_id, run.index, run.scenario, run.params, result)
    return path


def test_success_rates_and_worst(db) -> None:
    df = read_runs(db)
    rates = success_rates(df, "model.size")
    assert rates["level"].tolist() == [0.1, 0.2]
    assert rates["rate"].tolist() == [1.0, 0.0]
    assert rates["runs"].tolist() == [2, 2]
    assert success_rates(df, "model.pattern")["rate"].tolist() == [0.5, 0.5]
    w = worst(df, 4)
    assert w["status"].tolist()[:2] == ["diverged at t = 0.400 s", "not settled"]
    assert w["max_tracking_error"].tolist()[2:] == [2e-6, 1e-6]


def test_random_axes_are_binned() -> None:
    import pandas as pd

    df = pd.DataFrame({"x": [i / 40 for i in range(40)], "scenario": "s", "status": "stable"})
    lv = levels(df, "x")
    assert lv.nunique() == 8
    assert lv.iloc[0] == pytest.approx(df["x"].iloc[:5].median())


def test_write_report(db, tmp_path) -> None:
    out = tmp_path / "report"
    paths = write_report(db, out, heatmap=["model.size", "model.pattern"], count=2)
    names = sorted(p.name for p in paths)
    assert names == [
        "errors.png",
        "heatmap_model_size_model_pattern.png",
        "report.md",
        "success_model_pattern.png",
        "success_model_size.png",
    ]
    for p in paths:
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (out / "report.md").read_text()
    diverged = read_runs(db).query("status.str.startswith('diverged')")["run_id"].iloc[0]
    assert f"flexjoint sweep-rerun {db} {diverged} --out {diverged}.npz" in text
    assert text.index(diverged) < text.index("not settled**")
    assert "| iris-known | stable | 2 |" in text
    assert "| iris-known | diverged | 1 |" in text  # "diverged at t = 0.400 s", by kind
    assert not list(out.glob(".*.tmp"))  # atomic writes leave no temporary file


def test_report_errors(db, tmp_path) -> None:
    with pytest.raises(SweepError, match=r"--heatmap takes two of the sweep's axes"):
        write_report(db, tmp_path / "o", heatmap=["model.size", "gains.K_lD"])
    with pytest.raises(SweepError, match="not a sweep database"):
        write_report(tmp_path / "none.db", tmp_path / "o")
