"""Run status: real runs get the status of what their closed loop did, hand-made logs too.

The real runs are the paper's IRIS scenarios: the rigid-model controller fed rotor angles
(Fig. 8) keeps a limit cycle (its error swings by about 0.07 rad around 0.69 rad to the
end); the single-bound robust law before the amendment of docs/scenario.md chatters (u1
jumps by about 7 N m between ticks, issue 10 item 7); the wrong model without adaptation
(Fig. 6) keeps a steady offset of about 0.014 rad.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.analysis.metrics import run_metrics
from flexjoint.analysis.status import STATUSES, SettleTolerances, run_status
from flexjoint.cli import main
from flexjoint.loop.runlog import SIGNALS, RunLog
from flexjoint.scenarios import SCENARIOS, build

#: The IRIS run whose robust term chatters: the variant kept from before the amendment
#: (named ...-v1 once the amendment is the default), else the default law of today.
CHATTERING = (
    "iris-adaptive-robust-v1" if "iris-adaptive-robust-v1" in SCENARIOS else "iris-adaptive-robust"
)


@pytest.fixture(scope="module")
def runs() -> dict[str, RunLog]:
    names = ("iris-known", "iris-rigid-rotor", "iris-nonadaptive", CHATTERING)
    return {name: build(name).simulate(progress=False) for name in names}


def test_a_limit_cycle_is_oscillating(runs) -> None:
    m = run_metrics(runs["iris-rigid-rotor"])
    assert m.status == "oscillating" and "limit cycle" in m.reason
    assert m.max_tracking_error > 0.5  # what the old status called "stable"


def test_a_chattering_input_is_chattering(runs) -> None:
    m = run_metrics(runs[CHATTERING])
    assert m.status == "chattering"
    assert m.max_input_step > 1.0  # N m between two ticks
    assert "u[0] jumps by up to" in m.reason


def test_a_steady_offset_is_not_settled_and_a_settled_run_is_stable(runs) -> None:
    offset = run_metrics(runs["iris-nonadaptive"])
    assert offset.status == "not settled" and 0.005 < offset.max_tracking_error < 0.05
    known = run_metrics(runs["iris-known"])
    assert known.status == "stable" and known.max_tracking_error < 1e-3
    assert known.max_input_step < 1e-6
    # a looser tolerance accepts the offset; a window after the end judges nothing
    loose = SettleTolerances(tracking=0.05)
    assert run_metrics(runs["iris-nonadaptive"], tolerances=loose).status == "stable"
    assert run_metrics(runs["iris-rigid-rotor"], settle=6.0).status == "too short"


def test_a_run_shorter_than_the_window_says_so() -> None:
    log = build("iris-known", 2.5).simulate(progress=False)
    m = run_metrics(log)
    assert m.status == "too short" and np.isnan(m.max_tracking_error)
    assert "ends at t = 2.500 s, before the settle time 3 s" in m.reason
    assert run_metrics(log, settle=2.2).status == "stable"


def _log(u: np.ndarray, e: np.ndarray) -> RunLog:
    """A 1-joint, 1-constraint log at 1 kHz with input ``u`` and tracking error ``e``."""
    N = len(u)
    sig = {s: np.zeros((N, 1)) for s in SIGNALS if s != "t"}
    sig["t"] = np.arange(N) * 1e-3
    sig["u"] = u.reshape(N, 1)
    sig["q"] = e.reshape(N, 1)
    sig["lam"] = sig["lam_des"] = np.full((N, 1), 10.0)
    return RunLog(sig, {}, {"scenario": "hand-made"})


def test_the_criteria_on_hand_made_signals() -> None:
    t = np.arange(5001) * 1e-3  # 5 s
    smooth = 5.0 + np.sin(2 * np.pi * t)
    calm = np.zeros_like(t)
    # +-1 N m alternating every tick on a 5 N m input: chattering
    assert run_status(_log(smooth + (-1.0) ** np.arange(len(t)), calm))[0] == "chattering"
    assert run_status(_log(smooth, calm))[0] == "stable"
    # a 0.1 rad, 2 Hz error that does not decay: oscillating; one that decays: not settled
    cycle = 0.1 * np.sin(4 * np.pi * t)
    assert run_status(_log(smooth, cycle))[0] == "oscillating"
    decaying = 0.1 * np.exp(-t) * np.sin(4 * np.pi * t)  # 5e-3 rad left at 3 s, 8e-4 at 4.8 s
    status, reason = run_status(_log(smooth, decaying))
    assert status == "not settled" and "max |q - q_d| = 0.00" in reason
    assert run_status(_log(smooth, decaying), 4.8)[0] == "stable"
    assert run_status(_log(smooth, np.full_like(t, 0.01)))[0] == "not settled"
    assert set(STATUSES) == {
        "stable",
        "not settled",
        "oscillating",
        "chattering",
        "saturated",
        "too short",
    }


def test_bad_tolerances_are_named() -> None:
    for field, bad in (("tracking", 0.0), ("force", -0.01), ("decay", float("inf"))):
        with pytest.raises(fj.SimulationError, match=f"SettleTolerances.{field} must be finite"):
            SettleTolerances(**{field: bad})
    with pytest.raises(fj.SimulationError, match="SettleTolerances.crossings must be a number"):
        SettleTolerances(crossings="4")  # type: ignore[arg-type]


def test_reproduce_and_simulate_use_the_settle_option(tmp_path, capsys) -> None:
    out = tmp_path / "results"
    args = ["reproduce", "--out", str(out), "--only", "iris-known", "--duration", "2.5"]
    assert main([*args, "--settle", "2.2", "--no-html"]) == 0
    md = (out / "metrics.md").read_text()
    assert "max abs(q - q_d) after 2.2 s [rad]" in md and "after 3 s" not in md
    (row,) = json.loads((out / "metrics.json").read_text())
    assert row["status"] == "stable" and row["settle"] == 2.2
    saved = RunLog.load(out / "iris-known.npz")
    assert saved.metadata["run_status"] == "stable" and saved.metadata["settle"] == 2.2
    assert "after 2.2 s" in capsys.readouterr().out
    log_path = tmp_path / "short.npz"
    run = ["simulate", "--scenario", "iris-known", "--duration", "2.5", "--out", str(log_path)]
    assert main(run) == 0  # default settle 3 s: the run is too short to judge
    text = capsys.readouterr().out
    assert "| too short |" in text and "before the settle time 3 s" in text
    assert RunLog.load(log_path).metadata["run_status"] == "too short"
    assert main([*run, "--settle", "-1"]) == 2
    assert "settle must be finite and >= 0" in capsys.readouterr().err
