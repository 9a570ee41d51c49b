"""Controllers and gains on arms with rigid joints (docs/rigid_joints.md), Python reference."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import IRIS_RADIUS

import flexjoint as fj
from flexjoint.controllers.gains import MotionGains, TorqueGains, check_gains
from flexjoint.controllers.motion import AdaptiveMotionStage, ConstrainedMotionStage
from flexjoint.controllers.recipe import rigid_baseline, two_stage
from flexjoint.controllers.torque import JointTorqueStage
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.controllers.tuning.loops import effective_inertia, motion_loop_radius, rigid_rate
from flexjoint.scenarios.constants import IRIS_GAINS, IRIS_Q0
from flexjoint.scenarios.iris import iris_reference


def _system(rigid: list[str]) -> fj.ConstrainedRobot:
    robot = fj.load_iris()
    robot = robot.with_drives(robot.drives.with_rigid(rigid))
    return fj.ConstrainedRobot(
        robot, fj.Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS), q_ref=IRIS_Q0
    )


def test_rotor_feedback_on_a_rigid_joint_is_refused() -> None:
    model = _system(["joint2"])
    with pytest.raises(fj.ControllerError, match=r"\['joint2'\].*rigid"):
        rigid_baseline(model, iris_reference(model), IRIS_GAINS, feedback="rotor")


def test_model_derivatives_need_every_spring_torque() -> None:
    model = _system(["joint2"])
    with pytest.raises(fj.ControllerError, match="rigid joint whose spring torque"):
        two_stage(model, iris_reference(model), IRIS_GAINS, derivatives="model")


def test_torque_gains_must_fit_the_flexible_joints() -> None:
    robot = _system(["joint2"]).robot
    stage = JointTorqueStage(robot, TorqueGains.make(2, (0.015, 0.012), (20.0, 25.0)))
    assert stage.gains.K_tD.tolist() == [0.015]  # the flexible joint's entry of (n,) gains
    assert stage.P_t.shape == (5,)  # 4 n_f + 1
    with pytest.raises(fj.ControllerError, match="1 flexible joints"):
        JointTorqueStage(robot, TorqueGains.make(3, 0.01, 20.0))


def test_adaptive_feedforward_at_the_true_parameters_equals_the_known_one() -> None:
    system = _system(["joint2"])
    ref = iris_reference(system)
    g = MotionGains.make(2, 1, 2.0, 25.0, 10.0)
    known = ConstrainedMotionStage(system, ref, g)
    adaptive = AdaptiveMotionStage(system, ref, g)
    q, dq, z = np.array([-1.2, np.pi / 3]), np.array([0.4, 0.0]), np.array([0.1])
    a = adaptive.desired_torque(0.3, q, dq, z, adaptive.initial_parameters()).tau_sd
    b = known.desired_torque(0.3, q, dq, z).tau_sd
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


@pytest.mark.slow  # a closed loop of seconds on the Python backend
def test_all_rigid_two_stage_tracks() -> None:
    truth, model = _system(["joint1", "joint2"]), _system(["joint1", "joint2"])
    plant = fj.Plant(truth, backend="python")
    c = two_stage(model, iris_reference(model), IRIS_GAINS, backend="python")
    assert c.torque.gains.K_tD.shape == (0,)
    log = fj.simulate(plant, c, plant.state(IRIS_Q0), 2.5)
    assert log.status == "completed"
    assert np.abs(log.q - log.q_des).max(axis=1)[-1] < 1e-5  # 0.5 s after the move
    assert abs(log.lam[-1, 0] - 10.0) < 1e-3
    # u = tau_sd + B_m q' on every joint (no torque stage)
    np.testing.assert_allclose(
        log.u, log.tau_sd + truth.robot.rotor_damping * log.dq, rtol=1e-12, atol=1e-12
    )


def test_check_gains_has_no_torque_loop_on_a_rigid_joint() -> None:
    system = _system(["joint2"])
    motion = MotionGains.make(2, 1, 2.0, 25.0, 10.0)
    torque = TorqueGains.make(2, (0.015, 1e-9), (20.0, 1e-9))  # the rigid joint's: unused
    check = check_gains(motion, torque, system=system, period=1e-3)
    assert check.margins[1] == np.inf and check.margins[0] > 0 and check.ok
    a = effective_inertia(system, system.project(IRIS_Q0)[None])
    # the dependent rigid joint's loop is the motion loop with the largest Lambda_l
    assert check.sampled[1] == pytest.approx(motion_loop_radius(a[1], 2.0, 25.0, 1e-3))


def test_rigid_rate_is_the_stability_edge() -> None:
    T, factors = 1e-3, (1.0, np.sqrt(2.0), 2.0)
    w = rigid_rate(T, factors)
    for a in (1e-3, 0.5, 20.0):  # the edge does not depend on the inertia
        assert max(motion_loop_radius(a, f * w * a, f * w, T) for f in factors) < 1.0
        w_up = 1.001 * w
        assert max(motion_loop_radius(a, f * w_up * a, f * w_up, T) for f in factors) >= 1.0


def test_design_gains_on_a_mixed_arm() -> None:
    system = _system(["joint2"])
    g = design_gains(system, 1e-3, q=system.project(IRIS_Q0))
    assert g.torque.K_tD[1] == 1.0 and g.torque.Lambda_t[1] == 1.0  # unused
    check = check_gains(g.motion, g.torque, system=system, period=1e-3)
    assert check.ok and np.isinf(check.margins[1])
