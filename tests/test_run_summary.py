"""fj.summarize: the verdict and errors in one call; a diverged run says so, and when."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.analysis.metrics import run_metrics
from flexjoint.analysis.taskspace_metrics import relative_force_error

Q_CIRCLE = np.array([-np.pi / 2, np.pi / 3])


@pytest.fixture(scope="module")
def iris_run() -> tuple[fj.ConstrainedRobot, fj.RunLog]:
    robot = fj.load_iris()
    system = fj.ConstrainedRobot(
        robot, fj.Sphere("tool", (0, 0, 0), 0.3313305483867716), q_ref=Q_CIRCLE
    )
    plant = fj.Plant(system)
    x0 = plant.state(Q_CIRCLE)
    log = fj.simulate(plant, fj.ConstantTorque(robot.gravity(Q_CIRCLE), kappa=1), x0, 0.2)
    return system, log


def test_one_call_matches_the_separate_ones(iris_run):
    system, log = iris_run
    summary = fj.summarize(log, settle=0.1)
    separate = run_metrics(log, 0.1)
    assert isinstance(summary, fj.analysis.RunSummary)
    assert (summary.status, summary.reason, summary.settle) == (
        separate.status,
        separate.reason,
        0.1,
    )
    assert summary.max_tracking_error == separate.max_tracking_error
    assert summary.max_force_error == separate.max_force_error
    if np.max(np.abs(log.lam_des[log.t >= 0.1])) > 0:
        assert summary.relative_force_error == relative_force_error(log, 0.1)
    else:  # ConstantTorque asks for no force: undefined, not an error
        assert math.isnan(summary.relative_force_error)
    assert math.isnan(summary.tool_path_error) and summary.stopped is None
    assert fj.relative_force_error is relative_force_error  # exported


def test_a_diverged_run_says_it_diverged_and_when(iris_run):
    system, _ = iris_run
    plant = fj.Plant(system)
    x0 = plant.state(Q_CIRCLE)
    push = fj.ConstantTorque(system.robot.gravity(Q_CIRCLE) + 5.0, kappa=1)
    log = fj.simulate(plant, push, x0, 1.0, bounds={"dq": 0.5}, raise_on_divergence=False)
    assert log.diverged
    t = log.metadata["diverged_at"]
    summary = fj.summarize(log, settle=0.0)
    assert summary.stopped is not None and f"diverged at t = {t:.4g} s" in summary.stopped
    assert math.isnan(summary.max_tracking_error) and summary.status.startswith("diverged")
    path = fj.LinePath((0, 0, 0), (0.1, 0, 0), duration=1.0)
    with pytest.raises(fj.loop.RunLogError, match=f"diverged at t = {t:.4g} s") as info:
        fj.tool_path_error(log, system, path, settle=0.0)
    assert "run longer" not in str(info.value)


def test_torque_limits_from_a_sequence():
    robot = fj.load_example_robot("ur5")
    limited = robot.with_torque_limits([150, 150, 150, 28, 28, None])
    assert [limited.drives[n].torque_limit for n in robot.joint_names] == [
        150,
        150,
        150,
        28,
        28,
        None,
    ]
    assert limited.with_torque_limits(np.full(6, 10.0)).drives["elbow_joint"].torque_limit == 10.0
    with pytest.raises(fj.DriveError, match="give 2 values for 6 joints"):
        robot.with_torque_limits([1.0, 2.0])
    with pytest.raises(fj.DriveError, match="joint 'wrist_1_joint'.*> 0"):
        robot.with_torque_limits([1, 1, 1, -1, 1, 1])
