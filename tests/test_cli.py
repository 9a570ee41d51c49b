"""The flexjoint command line.

``simulate`` runs on both backends (the ``backend`` fixture, passed as
``--backend``); the run log says which backend ran, and the tests check it.
"""

from __future__ import annotations

import json

import numpy as np
from conftest import SLOW_ON_PYTHON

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


@SLOW_ON_PYTHON
def test_simulate_any_arm_says_what_it_chose(tmp_path, capsys, backend) -> None:
    from flexjoint.benchmarking.arms import urdf_file

    out = tmp_path / "arm.npz"
    urdf = str(urdf_file("planar3_continuous.urdf"))
    args = ["simulate", "--robot", urdf, "--duration", "0.3", "--force", "5", "--out", str(out)]
    rc = main([*args, "--backend", backend, "--plot", str(tmp_path / "fig")])
    assert rc == 0
    printed = capsys.readouterr().out
    for what in ("tool: 'tool'", "start: ", "surface: table", "force 5 N", "gains (designed)"):
        assert what in printed
    log = fj.RunLog.load(out)
    assert ran_on(log, backend)
    assert log.metadata["scenario"] == "arm:planar3_continuous"
    assert log.metadata["tool"] == "tool" and log.metadata["settle"] == 0.25
    assert log.metadata["run_status"] in printed and np.isclose(log.t[-1], 0.3)
    assert (tmp_path / "fig" / "arm-planar3_continuous.png").stat().st_size > 10_000
    q0 = ",".join(str(v) for v in log.q[0])
    assert main(["simulate", "--robot", urdf, "--duration", "0.05", "--q0", q0]) == 0
    assert "start: given" in capsys.readouterr().out


def test_simulate_any_arm_bad_input_exits_2(tmp_path, capsys) -> None:
    statue = tmp_path / "statue.urdf"  # only a fixed joint
    statue.write_text(
        '<robot name="statue"><link name="base"/><link name="top"><inertial><mass value="1"/>'
        '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="weld" type="fixed"><parent link="base"/><child link="top"/></joint></robot>'
    )
    cases = [
        (["--robot", str(statue)], "the robot has no moving joint"),
        (["--robot", "ur5", "--rigid", "elbow_joint,ankle"], "rigid joint 'ankle' is not a joint"),
        (["--robot", "ur5", "--tool", "hand"], "tool frame 'hand' does not exist; candidates"),
        (["--robot", "ur5", "--tool", "base_link"], "'base_link' does not move"),
        (["--robot", "ur5", "--q0", "1,2,3"], "q0 has 3 values"),
        (["--robot", "ur5", "--q0", "0,9,0,0,0,0"], "outside its limits"),
        (["--robot", "ur5", "--force", "-3"], "force must be finite and >= 0"),
        (["--robot", "ur5", "--surface", "cone"], "unknown surface 'cone'"),
        (["--robot", "no_arm"], "'no_arm' is neither a .urdf file"),
        (["--robot", "ur5", "--order", "9"], "--order and --base-parameters"),
        (["--robot", "ur5", "--scenario", "iris-known"], "not allowed with argument"),
        ([], "one of the arguments --scenario --robot is required"),
    ]
    for extra, message in cases:
        try:
            rc = main(["simulate", *extra])
        except SystemExit as exc:  # argparse's usage errors
            rc = exc.code
        err = capsys.readouterr().err
        assert rc == 2 and message in err, (extra, err)


def test_simulate_any_arm_with_rigid_joints(tmp_path) -> None:
    out = tmp_path / "rigid.npz"
    rc = main(
        ["simulate", "--robot", "ur5", "--rigid", "wrist_3_joint", "--duration", "0.1"]
        + ["--out", str(out)]
    )
    assert rc == 0
    log = fj.RunLog.load(out)
    assert log.metadata["rigid"] == ["wrist_3_joint"]


def test_reproduce_keeps_the_paper_s_rk4_and_simulate_takes_auto(tmp_path) -> None:
    # docs/integrators.md: the Section 4 reproduction stays RK4 at 1e-4 s, other runs "auto"
    args = ["--only", "iris-known", "--duration", "0.05", "--no-html"]
    assert main(["reproduce", "--out", str(tmp_path), *args]) == 0
    meta = fj.RunLog.load(tmp_path / "iris-known.npz").metadata
    assert (meta["integrator"], meta["max_step"]) == ("rk4", 1e-4)
    assert "integrator_choice" not in meta
    out = tmp_path / "sim.npz"
    argv = ["simulate", "--scenario", "iris-known", "--duration", "0.05", "--out", str(out)]
    assert main(argv) == 0
    meta = fj.RunLog.load(out).metadata
    assert meta["integrator"] == meta["integrator_choice"]["method"] == "rk8"


def test_simulate_takes_the_tolerances_and_refuses_a_bad_one(tmp_path, capsys) -> None:
    out = tmp_path / "run.npz"
    base = ["simulate", "--scenario", "iris-known", "--duration", "0.05", "--integrator"]
    assert main([*base, "dopri5", "--rtol", "1e-6", "--atol", "1e-8", "--out", str(out)]) == 0
    meta = fj.RunLog.load(out).metadata
    assert (meta["rtol"], meta["atol"]) == (1e-6, 1e-8)
    assert main([*base, "dopri5", "--rtol", "0"]) == 2
    assert "rtol must be finite and > 0, got 0.0" in capsys.readouterr().err
