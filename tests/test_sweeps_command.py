"""The sweep commands: --example, --dry-run, export, rerun, and bad input (exit status 2)."""

from __future__ import annotations

import csv
import importlib.util

import numpy as np

from flexjoint.cli import main
from flexjoint.loop.runlog import RunLog
from flexjoint.sweeps import read_runs, spec_from_text
from flexjoint.sweeps.execute import execute
from flexjoint.sweeps.store import SweepStore

TEXT = """
[sweep]
scenario = "iris-nonadaptive"
duration = 0.4
settle = 0.2
[axes."model.size"]
values = [0.1, 0.3]
"""


def test_example_and_dry_run(tmp_path, capsys) -> None:
    assert main(["sweep", "--example"]) == 0
    text = capsys.readouterr().out
    spec = spec_from_text(text)
    assert spec.size() >= 16 and spec.scenarios[0].startswith("iris-")
    path = tmp_path / "example.toml"
    path.write_text(text)
    assert main(["sweep", str(path), "--dry-run", "--show", "3"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"{spec.size()} runs ({spec.size()} to do, 0 already in no db)"
    assert out[1].split()[:2] == ["0", spec.runs()[0].run_id]
    assert out[4] == f"  ... ({spec.size() - 3} more)"


def _db(tmp_path):
    """A database with one real run (executed here, as a worker would) of TEXT's two."""
    spec = spec_from_text(TEXT)
    db = tmp_path / "r.db"
    run = spec.runs()[1]
    task = {"scenario": run.scenario, "duration": 0.4, "settle": 0.2, "params": run.params}
    with SweepStore(db, spec.canonical(), spec.parameters) as store:
        store.add(run.run_id, run.index, run.scenario, run.params, execute(task))
    (tmp_path / "s.toml").write_text(TEXT)
    return spec, db, run


def test_export_and_rerun(tmp_path, capsys) -> None:
    spec, db, run = _db(tmp_path)
    assert main(["sweep", str(tmp_path / "s.toml"), "--dry-run", "--out", str(db)]) == 0
    assert capsys.readouterr().out.startswith(f"2 runs (1 to do, 1 already in {db})")
    assert main(["sweep-export", str(db), "--csv", str(tmp_path / "r.csv")]) == 0
    with open(tmp_path / "r.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["run_id"] for r in rows] == [run.run_id]
    assert rows[0]["model.size"] == "0.3"
    row = read_runs(db).iloc[0]
    assert main(["sweep-rerun", str(db), run.run_id, "--out", str(tmp_path / "one.npz")]) == 0
    out = capsys.readouterr().out
    assert f"status: {row['status']}" in out
    log = RunLog.load(tmp_path / "one.npz")
    err = float(np.max(np.abs(log.q[log.t > 0.2] - log.q_des[log.t > 0.2])))
    assert err == row["max_tracking_error"]  # the rerun is the run of the sweep
    assert log.metadata["sweep_parameters"] == {"model.size": 0.3}
    parquet = ["sweep-export", str(db), "--parquet", str(tmp_path / "r.parquet")]
    if importlib.util.find_spec("pyarrow") is None:
        assert main(parquet) == 2
        assert "--parquet needs pyarrow" in capsys.readouterr().err
    else:
        assert main(parquet) == 0 and (tmp_path / "r.parquet").stat().st_size > 0


def test_bad_input_exits_2(tmp_path, capsys) -> None:
    spec, db, run = _db(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text(TEXT + '[axes."model.mass"]\nvalues = [1]\n')
    assert main(["sweep", str(bad), "--out", str(tmp_path / "x.db")]) == 2
    assert "unknown parameter 'model.mass'" in capsys.readouterr().err
    changed = tmp_path / "changed.toml"
    changed.write_text(TEXT.replace("0.3]", "0.4]"))
    assert main(["sweep", str(changed), "--out", str(db)]) == 2
    assert "holds a sweep of another spec" in capsys.readouterr().err
    foreign = tmp_path / "notes.db"
    foreign.write_text("not a database\n" * 50)
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(foreign)]) == 2
    assert "is not a SQLite database" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "s.toml")]) == 2
    assert "give --out RESULTS.db" in capsys.readouterr().err
    assert main(["sweep-rerun", str(db), "0123456789abcdef"]) == 2
    assert "no run '0123456789abcdef'" in capsys.readouterr().err
    assert main(["sweep-report", str(db), "--out", str(tmp_path / "o"), "--heatmap", "a,b"]) == 2
    assert "--heatmap takes two of the sweep's axes" in capsys.readouterr().err
    assert not (tmp_path / "x.db").exists()
