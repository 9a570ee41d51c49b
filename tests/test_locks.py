"""example-robot-data arms: every serial arm loads, grippers locked by default, drives in code.

The joint counts are the arms' own (read off their URDFs by hand: a UR has six joints, a
Panda seven plus two fingers, ...), not computed by the code under test.
"""

from __future__ import annotations

import example_robot_data as erd
import numpy as np
import pytest

import flexjoint as fj
from flexjoint.model.example_robots import DEFAULT_LOCKS, NOT_SERIAL, SERIAL_ARMS
from flexjoint.model.loading import load_example_robot, load_urdf
from flexjoint.model.robot import default_drive

#: Moving joints of each serial arm once its gripper is locked.
ARM_JOINTS = {
    "panda": 7,
    "panda_collision": 7,
    "ur3": 6,
    "ur3_limited": 6,
    "ur3_gripper": 6,
    "ur5": 6,
    "ur5_limited": 6,
    "ur5_gripper": 6,
    "ur10": 6,
    "ur10_limited": 6,
    "kinova": 6,
    "z1": 6,
    "talos_arm": 6,
    "xarm7": 7,
    "so100": 5,
    "so101": 5,
    "bravo7_gripper": 6,
    "bravo7_no_ee": 6,
    "bluevolta_bravo7_gripper": 6,
    "bluevolta_bravo7_no_ee": 6,
    "falcon_bravo7_gripper": 6,
    "falcon_bravo7_no_ee": 6,
    "double_pendulum": 2,
    "double_pendulum_continuous": 2,
    "double_pendulum_simple": 2,
    "asr_twodof": 2,
    "finger_edu": 3,
}


def test_the_documented_lists_name_real_robots() -> None:
    known = set(erd.robots_loader.ROBOTS)
    assert set(SERIAL_ARMS) == set(ARM_JOINTS)
    assert set(SERIAL_ARMS) <= known and set(NOT_SERIAL) <= known
    assert set(DEFAULT_LOCKS) <= set(SERIAL_ARMS)


@pytest.mark.parametrize("name", SERIAL_ARMS)
def test_every_serial_arm_loads_with_its_gripper_locked(name) -> None:
    robot = load_example_robot(name)
    assert robot.n == ARM_JOINTS[name]
    assert robot.model.nq == robot.n  # continuous joints are angles
    assert not set(DEFAULT_LOCKS.get(name, ())) & set(robot.joint_names)
    assert robot.source is not None and robot.source.locked_joints == DEFAULT_LOCKS.get(name, ())
    q = robot.neutral()
    D = robot.mass_matrix(q)
    assert np.all(np.linalg.eigvalsh(D) > 0)  # a physical robot


def test_talos_arm_loads_and_its_gripper_can_be_unlocked() -> None:
    """Its gripper's mimic joints are fixed joints in the URDF: no lock needed for them."""
    arm = load_example_robot("talos_arm")
    assert "gripper_left_joint" not in arm.joint_names
    free = load_example_robot("talos_arm", unlock=["gripper_left_joint"])
    assert free.joint_names[-1] == "gripper_left_joint" and free.n == 7


def test_a_locked_joint_named_like_a_link_and_the_visuals() -> None:
    """so100's gripper joint and link are both 'gripper' (Pinocchio's reduction refuses it)."""
    so100 = load_example_robot("so100")
    assert "gripper" not in so100.joint_names
    assert [f.name for f in so100.model.frames].count("gripper") == 2  # link and locked joint
    for robot in (so100, load_example_robot("kinova")):
        visuals = robot.visual_model()
        assert visuals.ngeoms > 0


def test_lock_and_unlock() -> None:
    z1 = load_example_robot("z1", unlock=["jointGripper"])
    assert z1.n == 7 and "jointGripper" in z1.joint_names
    ur5 = load_example_robot("ur5", lock=["wrist_3_joint"])
    assert ur5.n == 5 and ur5.source is not None
    assert ur5.source.locked_joints == ("wrist_3_joint",)
    again = fj.model.load_robot(ur5.source)  # a replay rebuilds the same robot
    assert again.joint_names == ur5.joint_names
    own = load_example_robot("panda", locked_joints=["panda_finger_joint1", "panda_finger_joint2"])
    assert own.n == 7
    with pytest.raises(
        fj.model.UnknownNameError, match=r"cannot unlock \['joint3'\].*jointGripper"
    ):
        load_example_robot("z1", unlock=["joint3"])
    with pytest.raises(fj.model.UnknownNameError, match=r"lock=\['wrist_3_joint'\]"):
        load_example_robot("ur5", lock="wrist_3_joint")
    with pytest.raises(fj.model.UnknownNameError, match="'no_such_joint': it does not exist"):
        load_example_robot("ur5", lock=["no_such_joint"])


def test_a_mimic_joint_unlocked_says_how_to_lock_it() -> None:
    with pytest.raises(fj.RobotModelError) as info:
        load_example_robot("panda", unlock=["panda_finger_joint2"])
    text = str(info.value)
    assert "'panda_finger_joint2' mimics joint 'panda_finger_joint1'" in text
    assert "lock=[...]" in text and "locked_joints=[...]" in text
    # the finger it mimics may move on its own once the mimic is locked
    one = load_example_robot("panda", unlock=["panda_finger_joint1"])
    assert one.n == 8 and one.joint_names[-1] == "panda_finger_joint1"


DRIVE = fj.JointDrive(inertia=0.03, damping=0.2, stiffness=3000.0)
UR5_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


def test_ur5_with_drives_given_in_code() -> None:
    one = load_example_robot("ur5", DRIVE)
    np.testing.assert_array_equal(one.stiffness, np.full(6, 3000.0))
    mapping = {name: DRIVE for name in UR5_JOINTS} | {
        "elbow_joint": fj.JointDrive(inertia=0.05, damping=0.5, stiffness=9000.0)
    }
    by_joint = load_example_robot("ur5", mapping)
    np.testing.assert_array_equal(by_joint.stiffness, [3000, 3000, 9000, 3000, 3000, 3000])
    table = load_example_robot("ur5", fj.Drives.of(mapping))
    np.testing.assert_array_equal(table.rotor_inertia, by_joint.rotor_inertia)
    default = load_example_robot("ur5")
    np.testing.assert_array_equal(default.stiffness, np.full(6, default_drive().stiffness))
    with pytest.raises(fj.DriveError, match="no drive for joints \\['wrist_3_joint'\\]"):
        load_example_robot("ur5", {n: DRIVE for n in UR5_JOINTS[:5]})


def test_drives_of_the_wrong_kind_say_how_to_pass_them() -> None:
    with pytest.raises(fj.DriveError) as info:
        load_example_robot("ur5", 3000.0)  # type: ignore[arg-type]
    text = str(info.value)
    assert "drives=3000.0 is a float" in text and "JointDrive(inertia=" in text
    assert ".drives.toml" in text and "looked for" not in text
    urdf = fj.model.loading.example_robot_urdf("ur5")[0]
    with pytest.raises(fj.DriveError, match="no drives given for joints.*pass drives=Drives"):
        load_urdf(urdf, default_drives=False)
