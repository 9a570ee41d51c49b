"""The any-arm scenario's start: neutral where it is well conditioned, else a named bent posture."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.benchmarking.arms import urdf_file
from flexjoint.scenarios.arm_start import (
    WELL_CONDITIONED,
    check_q0,
    choose_start,
    conditioning,
    joint_limits,
    postures,
    surface_normal,
    tangent_rank,
)

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def position_jacobian(robot: fj.FlexibleJointRobot, frame: str, q: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    return np.array(pin.getFrameJacobian(robot.model, data, robot.frame_id(frame), LWA)[:3])


def along_the_table(robot: fj.FlexibleJointRobot, frame: str, q: np.ndarray) -> float:
    """The tool's slowest speed along a horizontal table over its fastest (from Pinocchio)."""
    J = position_jacobian(robot, frame, q)
    return float(np.linalg.svd(J[:2], compute_uv=False)[1] / np.linalg.svd(J, compute_uv=False)[0])


def test_a_stretched_neutral_pose_is_left_for_a_bent_one() -> None:
    """The planar arm's neutral pose is stretched out horizontally: no joint moves its tool
    along the table there (x); UR5's (shoulder and elbow straight) hardly does."""
    planar = fj.load_urdf(urdf_file("planar3_continuous.urdf"))
    J = position_jacobian(planar, "tool", planar.neutral())
    assert np.linalg.norm(J[0]) < 1e-12 < np.linalg.norm(J[2])
    start, _, _ = choose_start(planar, "tool", "plane", 3.0)
    assert start.name != "neutral"
    J = position_jacobian(planar, "tool", start.q)
    assert np.linalg.norm(J[0]) > 0.2 * np.linalg.svd(J, compute_uv=False)[0]
    ur5 = fj.load_example_robot("ur5")
    assert along_the_table(ur5, "tool0", ur5.neutral()) < WELL_CONDITIONED
    start, system, motion = choose_start(ur5, "tool0", "plane", 3.0)
    assert start.name != "neutral" and start.name in start.reason
    assert along_the_table(ur5, "tool0", start.q) > 0.3
    assert start.conditioning.worst >= WELL_CONDITIONED
    # the surface goes through the tool at the start, and the motion moves every free joint
    assert np.max(np.abs(system.constraints[0].residual(system.points(start.q)[0]))) < 1e-12
    np.testing.assert_allclose(np.asarray(motion.goal) - np.asarray(motion.start), 0.1)


def test_a_well_conditioned_neutral_pose_is_kept_if_clear_of_the_table() -> None:
    panda = fj.load_example_robot("panda")
    # Panda's neutral (all zeros) is outside the limits of joints 4 and 6: clipped into them;
    # well conditioned, but link5 dips into a table through the tool there: passed over
    (neutral, q), *_ = postures(panda)
    assert neutral == "neutral, clipped into the limits"
    lo, hi = joint_limits(panda)
    expected = np.clip(np.zeros(7), lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo))
    np.testing.assert_allclose(q, expected, rtol=0, atol=1e-15)
    assert expected[3] < 0 < expected[5] and np.count_nonzero(expected) == 2
    start, _, _ = choose_start(panda, "panda_hand_tcp", "plane", 3.0)
    assert start.name == "bent 0.5 rad, alternating" and "clear of the table" in start.reason
    ur3 = fj.load_example_robot("ur3_limited")  # its neutral lies in its limits, but its wrist
    start = choose_start(ur3, "tool0", "plane", 3.0)[0]  # crosses the table: an aimed start
    assert start.name.startswith("tool down") and "clear of the table" in start.reason


def test_an_aimed_start_points_the_tool_down_in_front_of_the_base() -> None:
    """No named posture of ur3_gripper keeps its wrist off the table; the aimed ones (pink's
    IK) put the tool straight down in front of the base, each where its name says."""
    from flexjoint.scenarios.arm_postures import AIM_ERROR, aimed_postures

    ur3 = fj.load_example_robot("ur3_gripper")
    data = ur3.model.createData()
    fid, lo, hi = ur3.frame_id("tool0"), *joint_limits(ur3)
    found = 0
    for name, q in aimed_postures(ur3, "tool0"):
        pin.framesForwardKinematics(ur3.model, data, q)
        M = data.oMf[fid]
        # tool0's z axis leaves the flange along wrist_3's axis: straight down, to 1e-3 rad
        assert np.degrees(np.arccos(-M.rotation[2, 2])) < np.degrees(2 * AIM_ERROR)
        ahead = np.linalg.norm(M.translation[:2] - data.oMi[1].translation[:2])
        assert name == f"tool down, {ahead:.2f} m in front of the base, z {M.translation[2]:.2f} m"
        assert np.all(q >= lo) and np.all(q <= hi)
        found += 1
    assert found >= 3
    start = choose_start(ur3, "tool0", "plane", 3.0)[0]
    assert start.name.startswith("tool down") and "clear of the table" in start.reason


def test_conditioning_against_the_jacobian() -> None:
    """normal = |J_z| / s_1(J_p); tangent = s_2 of the x, y rows / s_1 (a 6-joint arm)."""
    ur5 = fj.load_example_robot("ur5")
    q = np.array([0.3, -1.0, 1.2, -0.8, 0.7, 0.1])
    J = position_jacobian(ur5, "tool0", q)
    s1 = np.linalg.svd(J, compute_uv=False)[0]
    c = conditioning(ur5, "tool0", q, np.array([0.0, 0.0, 1.0]), 2)
    assert c.normal == pytest.approx(np.linalg.norm(J[2]) / s1, rel=1e-12)
    assert c.tangent == pytest.approx(np.linalg.svd(J[:2], compute_uv=False)[1] / s1, rel=1e-12)
    assert tangent_rank(ur5, "tool0", np.array([0.0, 0.0, 1.0])) == 2


def test_an_arm_in_a_horizontal_plane_presses_on_a_wall() -> None:
    arm = fj.load_example_robot("asr_twodof")  # both axes vertical
    q = np.array([0.4, 0.8])
    normal, kind = surface_normal(arm, "Tip", q)
    assert kind == "wall" and normal[2] == 0.0 and np.linalg.norm(normal) == pytest.approx(1.0)
    tip = position_jacobian(arm, "Tip", q)
    assert np.linalg.norm(normal @ tip) > 0.01  # the joints move the tool along the normal
    assert surface_normal(fj.load_example_robot("ur5"), "tool0", q[:1].repeat(6))[1] == "table"


def test_given_starts_are_validated() -> None:
    ur5 = fj.load_example_robot("ur5")
    np.testing.assert_array_equal(check_q0(ur5, "0, -1, 1, -1, 1, 0"), [0, -1, 1, -1, 1, 0])
    with pytest.raises(fj.RobotModelError, match=r"q0 has 2 values \[0.0, 1.0\]; 'ur5' needs 6"):
        check_q0(ur5, "0,1")
    with pytest.raises(fj.RobotModelError, match="'0,a,1' must be 6 numbers"):
        check_q0(ur5, "0,a,1")
    with pytest.raises(fj.RobotModelError, match=r"q0\[1\] = 9 for joint 'shoulder_lift_joint'"):
        check_q0(ur5, [0, 9, 0, 0, 0, 0])
    with pytest.raises(fj.RobotModelError, match="finite"):
        check_q0(ur5, [0, np.nan, 0, 0, 0, 0])
    # a joint without a limit (the double pendulum's URDF gives none): any angle
    pendulum = fj.load_example_robot("double_pendulum")
    assert np.all(np.isinf(joint_limits(pendulum)[1]))
    np.testing.assert_array_equal(check_q0(pendulum, [7.0, -7.0]), [7.0, -7.0])
