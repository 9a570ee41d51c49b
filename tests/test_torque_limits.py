"""Motor torque limits (flexjoint.model.saturation, docs/friction.md): where they come from,
exact clipping and counts in the run log, the "saturated" status, bad input, and the
zero setting equal to today's run on both backends."""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.analysis.status import SettleTolerances, run_status
from flexjoint.exceptions import DriveError
from flexjoint.loop.runlog import RunLog
from flexjoint.model.errors import TorqueLimitError
from flexjoint.model.saturation import applied_torque

Q0 = np.array([-np.pi / 2, np.pi / 3])
RADIUS = 0.3313305483867716


def iris_plant(robot: fj.FlexibleJointRobot, backend: str = "auto") -> fj.Plant:
    return fj.Plant(
        fj.ConstrainedRobot(robot, fj.Sphere("tool", (0, 0, 0), RADIUS), q_ref=Q0), backend=backend
    )


def test_applied_torque_clips_exactly() -> None:
    u = np.array([-5.0, 0.5, 3.0, -1e9])
    lim = np.array([2.0, 1.0, np.inf, 7.0])
    assert np.array_equal(applied_torque(u, lim), [-2.0, 0.5, 3.0, -7.0])


def test_where_limits_come_from(panda, iris) -> None:
    assert np.all(np.isinf(panda.torque_limit))  # opt-in: no limit by default
    urdf = panda.with_torque_limits("urdf")  # the URDF's <limit effort>, link side
    assert np.array_equal(urdf.torque_limit, [87, 87, 87, 87, 12, 12, 12])
    one = panda.with_torque_limits({"panda_joint1": 10.0})
    assert one.torque_limit[0] == 10.0 and np.all(np.isinf(one.torque_limit[1:]))
    assert np.array_equal(iris.with_torque_limits(3.0).torque_limit, [3.0, 3.0])
    assert np.all(np.isinf(urdf.with_torque_limits(None).torque_limit))
    assert urdf.drives["panda_joint5"].torque_limit == 12.0


@pytest.mark.parametrize(
    ("limits", "words"),
    [
        (0.0, "torque_limit must be > 0 .*got 0.0"),
        (-2.0, "torque_limit must be > 0 .*got -2.0"),
        (float("nan"), "torque_limit must be > 0 .*got nan"),
        ("effort", "torque limits 'effort': use 'urdf'"),
        ({"elbow": 3.0}, r"joints \['elbow'\] that the robot does not have"),
        ({"joint1": -1.0}, "joint 'joint1' torque_limit must be > 0 .*got -1.0"),
    ],
)
def test_bad_limits_are_refused_naming_the_value(iris, limits, words) -> None:
    with pytest.raises(DriveError, match=words):
        iris.with_torque_limits(limits)


def test_a_limit_below_the_gravity_torque_at_the_start_is_refused(iris) -> None:
    robot = iris.with_torque_limits({"joint2": 0.5})
    plant = iris_plant(robot, "python")
    x0 = plant.state(Q0)
    G = iris.gravity(Q0)[1]
    assert abs(G) > 0.5
    with pytest.raises(
        TorqueLimitError,
        match=f"joint 'joint2' must hold a gravity torque of "
        f"{G:.4g} N m at the start, above its torque limit 0.5 N m",
    ):
        fj.simulate(plant, fj.ConstantTorque(iris.gravity(Q0), kappa=1), x0, 0.01)


def test_saturation_clips_exactly_and_counts_ticks_and_seconds(iris, backend, tmp_path) -> None:
    """Joint 2 asks for 3 N m against a 1.5 N m limit from tick 0: every tick saturates."""
    robot = iris.with_torque_limits({"joint2": 1.5})
    plant = iris_plant(robot, backend)
    assert plant.backend == backend
    x0 = plant.state(Q0)
    u = np.array([iris.gravity(Q0)[0], 3.0])
    log = fj.simulate(plant, fj.ConstantTorque(u, kappa=1), x0, 0.1, progress=False)
    assert np.array_equal(log.u_applied, np.clip(log.u, [-np.inf, -1.5], [np.inf, 1.5]))
    N = len(log)
    sat = log.metadata["saturation"]
    assert sat["joints"] == ["joint1", "joint2"]
    assert sat["ticks"] == [0, N]
    assert sat["seconds"] == [0.0, N * 1e-3]
    assert log.metadata["torque_limits"] == [None, 1.5]
    saved = RunLog.load(log.save(tmp_path / "sat.npz"))  # the log keeps both
    assert np.array_equal(saved.u_applied, log.u_applied) and np.array_equal(saved.u, log.u)
    assert saved.metadata["saturation"] == sat
    assert log.metadata["friction"]["motor_coulomb"] == [0.0, 0.0]
    # the plant applied the clipped torque: the same run with u = clip(u) is the same run
    same = fj.simulate(
        plant, fj.ConstantTorque(np.array([u[0], 1.5]), kappa=1), x0, 0.1, progress=False
    )
    assert np.array_equal(same.q, log.q)
    assert run_status(log, settle=0.05)[0] == "saturated"
    assert "u[1] saturated in 101 ticks" in run_status(log, settle=0.05)[1]


def test_the_saturated_status_on_hand_made_runs() -> None:
    """In the window, or more than `saturation` of the run, is "saturated"; else not."""
    t = np.arange(101) * 0.01
    N = len(t)
    zeros2, zeros1 = np.zeros((N, 2)), np.zeros((N, 1))

    def log(saturated_ticks: slice) -> RunLog:
        u = np.ones((N, 2))
        applied = u.copy()
        applied[saturated_ticks, 0] = 0.5
        signals = {
            "t": t,
            "q": zeros2,
            "dq": zeros2,
            "qm": zeros2,
            "dqm": zeros2,
            "q_des": zeros2,
            "lam": zeros1,
            "lam_des": zeros1,
            "tau_s": zeros2,
            "tau_sd": zeros2,
            "u": u,
            "psi": zeros1,
            "u_applied": applied,
        }
        return RunLog(signals, {}, {"status": "completed"})

    assert run_status(log(slice(0, 0)), settle=0.5)[0] == "stable"
    assert run_status(log(slice(0, 3)), settle=0.5)[0] == "stable"  # 3 % early: did not matter
    assert run_status(log(slice(0, 10)), settle=0.5)[0] == "saturated"  # 10 % > 5 %
    assert run_status(log(slice(0, 10)), 0.5, SettleTolerances(saturation=0.2))[0] == "stable"
    assert run_status(log(slice(90, 91)), settle=0.5)[0] == "saturated"  # in the window
    # a log without u_applied (older files) is judged as before
    old = log(slice(0, 0))
    del old.signals["u_applied"]
    assert run_status(old, settle=0.5)[0] == "stable"


def test_a_zero_setting_equals_todays_run(iris, backend) -> None:
    """Zero friction and limits that never bind give the ideal run to rounding."""
    loose = iris.with_torque_limits(1e6).with_drives(
        fj.Drives(
            tuple(
                (
                    n,
                    fj.JointDrive(
                        d.inertia,
                        d.damping,
                        d.stiffness,
                        friction=fj.model.Friction(0.0),
                        torque_limit=1e6,
                    ),
                )
                for n, d in iris.drives.joints
            )
        )
    )
    runs = []
    for robot in (iris, loose):
        plant = iris_plant(robot, backend)
        x0 = plant.state(Q0)
        u = iris.gravity(Q0) + np.array([0.2, -0.1])
        runs.append(fj.simulate(plant, fj.ConstantTorque(u, kappa=1), x0, 0.2, progress=False))
    a, b = runs
    assert np.array_equal(a.u_applied, a.u) and b.metadata["saturation"]["ticks"] == [0, 0]
    for name in ("q", "dq", "qm", "dqm", "lam"):
        assert np.allclose(a.signals[name], b.signals[name], rtol=1e-13, atol=1e-13), name


def test_urdf_limits_do_not_clip_the_papers_run() -> None:
    """IRIS's URDF effort (50 N m) is above what iris-known asks for: the same run."""
    from flexjoint.scenarios import build
    from flexjoint.scenarios.iris import iris_system

    built = build("iris-known")
    limited = built.plant.robot.with_torque_limits("urdf")
    assert np.array_equal(limited.torque_limit, [50.0, 50.0])
    log = built.simulate(progress=False)
    plant = fj.Plant(iris_system(limited), backend=built.plant.backend)
    same = fj.simulate(plant, built.controller, built.x0, built.duration, progress=False)
    assert float(np.max(np.abs(log.u))) < 50.0
    assert same.metadata["saturation"]["ticks"] == [0, 0]
    assert np.array_equal(same.q, log.q) and np.array_equal(same.u_applied, log.u)
