"""The any-arm scenario's tool frame: chosen beyond the last joint, or given and checked."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.scenarios.arm_tool import ADDED_TOOL, candidates, check_tool, last_joint, pick_tool


def test_tool_like_names_beyond_the_last_joint_are_chosen() -> None:
    for name, tool in (("ur5", "tool0"), ("panda", "panda_hand_tcp"), ("xarm7", "link_eef")):
        robot = fj.load_example_robot(name)
        choice = pick_tool(robot)
        assert choice.frame == tool and not choice.added
        assert tool in choice.reason and robot.model.names[last_joint(robot.model)] in choice.reason


def test_without_a_frame_beyond_the_last_joint_one_is_added_at_its_flange() -> None:
    robot = fj.load_example_robot("double_pendulum")  # link2's only frame sits on joint2
    choice = pick_tool(robot)
    assert choice.frame == ADDED_TOOL and choice.added and "flange" in choice.reason
    fid = robot.frame_id(ADDED_TOOL)
    frame = robot.model.frames[fid]
    assert robot.model.names[frame.parentJoint] == "joint2"
    com = np.array(robot.model.inertias[frame.parentJoint].lever)
    assert robot.model.joints[frame.parentJoint].shortname() == "JointModelRX"
    axis = np.array([1.0, 0.0, 0.0])  # joint2 swings about x
    across = com - (com @ axis) * axis  # about x: its link's tip, past the centre of mass
    tip = np.array(frame.placement.translation)
    assert np.linalg.norm(np.cross(tip, across)) < 1e-9 and tip @ across > across @ across
    # without geometry (no source): at the centre of mass, and said
    bare = fj.FlexibleJointRobot(pin.Model(fj.load_example_robot("double_pendulum").model),
                                 robot.drives)  # fmt: skip
    choice = pick_tool(bare)
    assert "centre of mass" in choice.reason and "no geometry" in choice.reason
    placed = bare.model.frames[bare.frame_id(ADDED_TOOL)].placement.translation
    np.testing.assert_allclose(placed, com, rtol=0, atol=0)
    # the tool moves with the last joint (the elbow frame did not)
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, np.array([0.3, 0.2]))
    J = pin.getFrameJacobian(robot.model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    assert np.linalg.norm(J[:3, 1]) > 0.05
    assert pick_tool(robot).frame == ADDED_TOOL  # twice: the frame is not added again
    assert sum(f.name == ADDED_TOOL for f in robot.model.frames) == 1


def test_a_given_tool_is_checked() -> None:
    robot = fj.load_example_robot("ur5")
    assert pick_tool(robot, "wrist_3_link").frame == "wrist_3_link"
    with pytest.raises(
        fj.model.UnknownNameError, match="'nope' does not exist; candidates: .*tool0"
    ):
        pick_tool(robot, "nope")
    with pytest.raises(fj.RobotModelError, match="'base_link' does not move.*first moving joint"):
        check_tool(robot, "base_link")
    assert "tool0" in candidates(robot)
