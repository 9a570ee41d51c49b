"""Any arm on a surface (``arm_scenario``): what it builds, its run, and its refusals."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SLOW_ON_PYTHON

import flexjoint as fj
from flexjoint.analysis.metrics import run_metrics
from flexjoint.analysis.status import run_status
from flexjoint.benchmarking.arms import urdf_file
from flexjoint.scenarios.any_arm import FORCE_RAMP, arm_scenario, load_arm, rigid_joints
from flexjoint.scenarios.arm_start import SPHERE_RADIUS

FIXED_ONLY = """<robot name="statue"><link name="base"/><link name="top"><inertial><mass value="1"/>
<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="weld" type="fixed"><parent link="base"/><child link="top"/></joint></robot>"""


@SLOW_ON_PYTHON
def test_an_arm_runs_on_a_plane_on_both_backends(backend) -> None:
    built = arm_scenario("double_pendulum", duration=0.6, backend=backend)
    meta = built.metadata
    assert built.plant.backend == backend
    assert built.controller.motion.system.robot is not built.plant.robot  # its own model
    assert meta["tool"] == "arm_tool" and meta["surface_kind"] == "table"
    assert meta["gains_source"] == "designed" and meta["settle"] == 0.5
    log = built.simulate(progress=False)
    assert log.metadata["controller_backend"] == backend
    # the force ramps smoothly from 0 to 10 N over FORCE_RAMP, the free joint moves
    assert log.lam_des[0, 0] == 0.0
    assert log.lam_des[np.searchsorted(log.t, FORCE_RAMP), 0] == pytest.approx(10.0)
    free = built.plant.system.independent
    assert abs(log.q_des[-1, free[0]] - log.q_des[0, free[0]]) > 0.05
    assert np.max(np.abs(log.q - log.q_des)) < 1e-3
    assert np.max(np.abs(log.lam[log.t > 0.5] - log.lam_des[log.t > 0.5])) < 0.1
    assert log.metadata["added_frames"][0]["name"] == "arm_tool"  # a replay re-adds it


def test_a_sphere_takes_the_force_as_its_multiplier() -> None:
    built = arm_scenario(str(urdf_file("planar3_continuous.urdf")), surface="sphere", force=4.0)
    sphere = built.plant.system.constraints[0]
    assert isinstance(sphere, fj.Sphere) and sphere.radius == SPHERE_RADIUS
    # lambda_d = F / (2 r): the force 2 r lambda on the tool is 4 N
    lam = built.controller.motion.reference.force(10.0)
    assert 2 * SPHERE_RADIUS * lam[0] == pytest.approx(4.0)


def test_a_given_start_and_tool_are_used() -> None:
    q0 = [0.3, -0.6, 0.9]
    built = arm_scenario(str(urdf_file("planar3_continuous.urdf")), q0=q0, tool="link3")
    assert built.metadata["start"] == "given" and built.metadata["tool"] == "link3"
    np.testing.assert_array_equal(built.x0[:3], q0)


def test_the_prismatic_arm_moves_its_lift_by_centimetres() -> None:
    built = arm_scenario(str(urdf_file("prismatic_arm.urdf")), duration=0.4)
    meta = built.metadata
    moves = dict(zip(meta["free_joints"], meta["motion"], strict=True))
    assert moves.get("lift", 0.01) == pytest.approx(0.01)
    assert all(v == pytest.approx(0.1) for k, v in moves.items() if k != "lift")
    log = built.simulate(progress=False)
    status, _ = run_status(log, 0.3)
    assert status != "diverged" and np.max(np.abs(log.q - log.q_des)) < 1e-3


def test_bad_input_is_refused_naming_the_value(tmp_path) -> None:
    with pytest.raises(
        fj.scenarios.ScenarioError, match=r"force must be finite and >= 0 \[N\].*-1"
    ):
        arm_scenario("ur5", force=-1)
    with pytest.raises(fj.scenarios.ScenarioError, match="unknown surface 'cube'"):
        arm_scenario("ur5", surface="cube")
    with pytest.raises(
        fj.model.UnknownNameError,
        match="rigid joint 'knee' is not a joint of 'ur5'.*shoulder_pan_joint",
    ):
        arm_scenario("ur5", rigid="elbow_joint,knee")
    with pytest.raises(fj.model.UnknownNameError, match="tool frame 'hand' does not exist"):
        arm_scenario("ur5", tool="hand")
    with pytest.raises(fj.RobotModelError, match="'world' does not move"):
        arm_scenario("ur5", tool="world")
    with pytest.raises(fj.RobotModelError, match="q0 has 2 values"):
        arm_scenario("ur5", q0="1,2")
    gains = {"K_lD": -2.0, "Lambda_l": 10.0, "k_I": 5.0, "K_tD": 0.01, "Lambda_t": 30.0}
    with pytest.raises(
        fj.controllers.GainError, match=r"K_lD entries must be finite and > 0, got \[-2.0"
    ):
        arm_scenario("double_pendulum", gains=gains)
    statue = tmp_path / "statue.urdf"
    statue.write_text(FIXED_ONLY)
    with pytest.raises(fj.RobotModelError, match="no moving joint"):
        arm_scenario(statue)
    with pytest.raises(fj.RobotModelError, match="no moving joint"):
        arm_scenario(fj.load_example_robot("double_pendulum", lock=["joint1", "joint2"]))
    with pytest.raises(fj.RobotModelError, match="'nosuch' is neither a .urdf file nor"):
        load_arm("nosuch")
    with pytest.raises(fj.RobotModelError, match=r"URDF file .*missing.urdf.* does not exist"):
        load_arm(str(tmp_path / "missing.urdf"))


def test_rigid_joint_names_are_parsed_and_checked() -> None:
    ur5 = fj.load_example_robot("ur5")
    assert rigid_joints(ur5, " wrist_3_joint, wrist_2_joint ") == ("wrist_3_joint", "wrist_2_joint")
    assert rigid_joints(ur5, "") == ()
    with pytest.raises(fj.model.UnknownNameError, match="twice"):
        rigid_joints(ur5, ["elbow_joint", "elbow_joint"])


@SLOW_ON_PYTHON
def test_rigid_joints_from_the_option(backend) -> None:
    """``rigid=`` makes the named joints rigid (``Drives.with_rigid``): no rotor state for them."""
    wrist = ("wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
    built = arm_scenario("ur5", rigid=",".join(wrist), duration=0.4, backend=backend)
    robot = built.plant.robot
    assert robot.rigid_joints == wrist and built.metadata["rigid"] == list(wrist)
    assert built.controller.motion.system.robot.rigid_joints == wrist  # the model's too
    assert built.x0.size == 2 * 6 + 2 * 3
    log = built.simulate(progress=False)
    assert log.metadata["plant_backend"] == backend
    assert np.max(np.abs(log.q - log.q_des)) < 1e-3


def test_a_given_robot_is_not_changed_by_the_added_tool_frame() -> None:
    robot = load_arm("double_pendulum")
    frames = robot.model.nframes
    built = arm_scenario(robot, duration=0.2)
    assert built.metadata["tool"] == "arm_tool"
    assert robot.model.nframes == frames and not robot.model.existFrame("arm_tool")
    assert built.plant.robot.model.existFrame("arm_tool")


def test_xarm7_with_its_urdf_friction_settles() -> None:
    # docs/arms.md: with the link damping in the design's joint loops (docs/gain_design.md)
    # xarm7's slowest designed rate is 157 1/s, not 2.4 1/s, and the arm settles
    built = arm_scenario("xarm7")
    assert min(built.metadata["gains"]["Lambda_l"]) > 100.0
    log = built.simulate(progress=False)
    after = log.t >= built.metadata["settle"]
    assert np.max(np.abs(log.q[after] - log.q_des[after])) < 1e-3
    assert np.max(np.abs(log.lam[after] - log.lam_des[after])) < 0.01 * 10.0
    assert run_metrics(log, built.metadata["settle"]).status == "stable"
