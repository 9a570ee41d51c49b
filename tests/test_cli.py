"""The flexjoint command line."""

from __future__ import annotations

import json

import numpy as np

import flexjoint as fj
from flexjoint.cli import main


def test_scenarios_lists_every_scenario(capsys) -> None:
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    from flexjoint.scenarios import SCENARIOS

    for name in SCENARIOS:
        assert name in out


def test_simulate_writes_log_and_figures(tmp_path, capsys) -> None:
    out = tmp_path / "run.npz"
    rc = main(
        [
            "simulate",
            "--scenario",
            "iris-known",
            "--duration",
            "0.2",
            "--out",
            str(out),
            "--plot",
            str(tmp_path / "fig"),
        ]
    )
    assert rc == 0
    log = fj.RunLog.load(out)
    assert log.metadata["scenario"] == "iris-known"
    assert np.isclose(log.t[-1], 0.2)
    assert (tmp_path / "fig" / "iris-known.png").stat().st_size > 10_000
    assert "iris-known" in capsys.readouterr().out


def test_unknown_scenario_is_a_clear_error(capsys) -> None:
    assert main(["simulate", "--scenario", "nope"]) == 2
    assert "unknown scenario 'nope'" in capsys.readouterr().err


def test_reproduce_reports_divergence_in_the_table(tmp_path) -> None:
    rc = main(
        [
            "reproduce",
            "--out",
            str(tmp_path),
            "--only",
            "iris-known",
            "iris-rigid-link",
            "--duration",
            "3.0",
            "--no-html",
        ]
    )
    assert rc == 0
    rows = {r["scenario"]: r for r in json.loads((tmp_path / "metrics.json").read_text())}
    assert rows["iris-known"]["status"] == "stable"
    assert rows["iris-rigid-link"]["status"].startswith("diverged at t = ")
    assert "diverged at t = " in (tmp_path / "metrics.md").read_text()
    assert (tmp_path / "fig3_iris-known.png").exists()
    assert (tmp_path / "fig7_iris-rigid-link.png").exists()
    assert fj.RunLog.load(tmp_path / "iris-rigid-link.npz").diverged


def test_simulate_options_reach_the_scenario(tmp_path) -> None:
    out = tmp_path / "base.npz"
    rc = main(
        [
            "simulate",
            "--scenario",
            "iris-adaptive-robust",
            "--duration",
            "0.05",
            "--base-parameters",
            "--derivatives",
            "model",
            "--order",
            "9",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    log = fj.RunLog.load(out)
    assert log.metadata["base_parameters"] is True
    assert log.metadata["derivatives"] == "model" and log.metadata["trajectory_order"] == 9
    assert log.extras["P_hat"].shape[1] < 20  # base parameters, not all 20


def test_backend_option_reaches_plant_and_controller(tmp_path) -> None:
    from conftest import require_native

    require_native()
    logs = {}
    for backend in ("native", "python"):
        out = tmp_path / f"{backend}.npz"
        args = ["simulate", "--scenario", "iris-known", "--duration", "0.05", "--out", str(out)]
        assert main([*args, "--backend", backend]) == 0
        logs[backend] = fj.RunLog.load(out)
        assert logs[backend].metadata["plant_backend"] == backend
        assert logs[backend].metadata["controller_backend"] == backend
    diff = np.max(np.abs(logs["native"].q - logs["python"].q))
    assert diff < 1e-11


def test_option_a_scenario_does_not_take(capsys) -> None:
    assert (
        main(["simulate", "--scenario", "panda-table", "--duration", "0.01", "--order", "9"]) == 2
    )
    assert "does not take option" in capsys.readouterr().err
