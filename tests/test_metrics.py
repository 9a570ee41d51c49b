"""Run metrics on hand-made logs (values known by construction)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.analysis.metrics import markdown_table, run_metrics, write_metrics
from flexjoint.analysis.status import SettleTolerances
from flexjoint.loop.runlog import SIGNALS, RunLog


def _log(N: int = 11, diverged_at: float | None = None) -> RunLog:
    t = np.linspace(0.0, 5.0, N)
    sig = {s: np.zeros((N, 2)) for s in SIGNALS if s not in ("t", "lam", "lam_des", "psi")}
    sig["t"] = t
    sig["lam"] = np.full((N, 1), 10.0)
    sig["lam_des"] = np.full((N, 1), 10.0)
    sig["psi"] = np.zeros((N, 1))
    sig["q"][:, 0] = np.where(t > 3.0, 0.01, 1.0)  # large error early, 0.01 rad late
    sig["lam"][t > 3.0, 0] = 10.5
    sig["u"][:, 1] = -7.0
    sig["psi"][4, 0] = -2e-9
    meta = {"scenario": "hand-made"}
    if diverged_at is not None:
        meta.update(status="diverged", diverged_at=diverged_at)
    return RunLog(sig, {}, meta)


def test_metrics_of_a_known_log() -> None:
    m = run_metrics(_log())
    assert m.scenario == "hand-made"
    assert m.max_tracking_error == 0.01
    assert m.max_force_error == 0.5
    assert m.max_input == 7.0
    assert m.max_drift == 2e-9
    assert m.duration == 5.0 and m.settle == 3.0
    # 0.01 rad and 0.5 N (5 % of 10 N) are above the default tolerances (1e-3 rad, 1 %)
    assert m.status == "not settled"
    assert "max |q - q_d| = 0.01 (tolerance 0.001)" in m.reason
    assert "max |lambda - lambda_d| = 0.5 (tolerance 0.1)" in m.reason
    loose = run_metrics(_log(), tolerances=SettleTolerances(tracking=0.02, force=0.06))
    assert loose.status == "stable" and loose.max_input_step == 0.0


def test_the_table_header_shows_the_settle_time_used() -> None:
    rows = [run_metrics(_log(), settle=2.0), run_metrics(_log(), settle=2.0)]
    text = markdown_table(rows)
    assert "max abs(q - q_d) after 2 s [rad]" in text and "after 3 s" not in text
    assert rows[0].max_tracking_error == 1.0  # t = 2.5 s, before the error drops, is in
    mixed = markdown_table([rows[0], run_metrics(_log())])
    assert "after settle" in mixed and "hand-made (settle 2 s)" in mixed
    assert "hand-made (settle 3 s)" in mixed
    for bad in (-1.0, float("nan"), "soon"):
        with pytest.raises(fj.SimulationError, match="settle must be"):
            run_metrics(_log(), settle=bad)  # type: ignore[arg-type]


def test_diverged_and_short_runs(tmp_path) -> None:
    short = _log().truncated(3)  # ends at t = 1 s, before the 3 s window
    assert run_metrics(short).status == "too short"
    assert "ends at t = 1.000 s, before the settle time 3 s" in run_metrics(short).reason
    short.metadata.update(status="diverged", diverged_at=1.25)
    m = run_metrics(short)
    assert np.isnan(m.max_tracking_error) and m.status == "diverged at t = 1.250 s"
    md, js = write_metrics([run_metrics(_log()), m], tmp_path)
    rows = json.loads(js.read_text())
    assert rows[1]["max_tracking_error"] is None  # NaN becomes null in JSON
    text = md.read_text()
    assert "diverged at t = 1.250 s" in text and "n/a" in text
    assert text == markdown_table([run_metrics(_log()), m])


def test_stopped_runs_say_how_and_when() -> None:
    for status in ("interrupted", "failed"):
        log = _log().truncated(4)
        log.metadata.update(status=status, stopped_at=1.5, message="why")
        assert run_metrics(log).status == f"{status} at t = 1.500 s"
