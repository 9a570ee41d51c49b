"""The flexjoint command line.

``simulate`` runs on both backends (the ``backend`` fixture, passed as
``--backend``); the run log says which backend ran, and the tests check it.
"""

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


def ran_on(log: fj.RunLog, backend: str) -> bool:
    return log.metadata["plant_backend"] == log.metadata["controller_backend"] == backend


def test_simulate_writes_log_and_figures(tmp_path, capsys, backend) -> None:
    out = tmp_path / "run.npz"
    rc = main(
        [
            "simulate",
            "--scenario",
            "iris-known",
            "--duration",
            "0.2",
            "--backend",
            backend,
            "--out",
            str(out),
            "--plot",
            str(tmp_path / "fig"),
        ]
    )
    assert rc == 0
    log = fj.RunLog.load(out)
    assert ran_on(log, backend)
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
            "--settle",
            "2.5",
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


def test_simulate_options_reach_the_scenario_python_only(tmp_path) -> None:
    # derivatives="model" runs in Python only (the kernel differences tau_sd)
    out = tmp_path / "base.npz"
    rc = main(
        [
            "simulate",
            "--scenario",
            "iris-adaptive-robust",
            "--duration",
            "0.05",
            "--backend",
            "python",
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
    assert ran_on(log, "python")
    assert log.metadata["base_parameters"] is True
    assert log.metadata["derivatives"] == "model" and log.metadata["trajectory_order"] == 9
    assert log.extras["P_hat"].shape[1] < 20  # base parameters, not all 20


def test_both_backends_run_the_same_simulation(tmp_path) -> None:
    from conftest import require_native

    require_native()
    logs = {}
    for backend in ("native", "python"):
        out = tmp_path / f"{backend}.npz"
        args = ["simulate", "--scenario", "iris-known", "--duration", "0.05", "--out", str(out)]
        assert main([*args, "--backend", backend]) == 0
        logs[backend] = fj.RunLog.load(out)
        assert ran_on(logs[backend], backend)
    diff = np.max(np.abs(logs["native"].q - logs["python"].q))
    assert diff < 1e-11


def test_option_a_scenario_does_not_take(capsys, backend) -> None:
    args = ["simulate", "--scenario", "panda-table", "--duration", "0.01", "--order", "9"]
    assert main([*args, "--backend", backend]) == 2
    assert "does not take option" in capsys.readouterr().err


def test_simulate_with_base_parameters_on_each_backend(tmp_path, backend) -> None:
    out = tmp_path / "base.npz"
    args = ["simulate", "--scenario", "iris-adaptive-robust", "--duration", "0.02"]
    assert main([*args, "--base-parameters", "--backend", backend, "--out", str(out)]) == 0
    log = fj.RunLog.load(out)
    assert ran_on(log, backend)
    assert log.metadata["base_parameters"] is True
    assert log.extras["P_hat"].shape[1] < 20
