"""The serial arms of ``example-robot-data`` and the joints locked on them by default.

A gripper's or hand's joints are not part of the arm a controller moves along a
surface: :func:`~flexjoint.model.loading.load_example_robot` locks them (at the
neutral configuration, or ``lock_configuration``) unless told otherwise
(``unlock=`` keeps some moving, ``lock=`` locks more, ``locked_joints=`` replaces
the list). The lists below are the documented defaults (docs/arms_loading.md).
Mimic joints that Pinocchio builds as moving joints are locked with the joint
they mimic (Panda's second finger); talos_arm's gripper mimic joints are
``type="fixed"`` in its URDF, so they never move and need no lock.
"""

from __future__ import annotations

#: Joints locked by default, per example-robot-data robot name (missing names: none).
DEFAULT_LOCKS: dict[str, tuple[str, ...]] = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
    "panda_collision": ("panda_finger_joint1", "panda_finger_joint2"),
    "z1": ("jointGripper",),
    "talos_arm": ("gripper_left_joint",),
    "so100": ("gripper",),
    "so101": ("gripper",),
    "bravo7_gripper": ("bravo_finger1_joint", "bravo_finger2_joint"),
    "bluevolta_bravo7_gripper": ("bravo_finger1_joint", "bravo_finger2_joint"),
    "falcon_bravo7_gripper": ("bravo_finger1_joint", "bravo_finger2_joint"),
}

#: The serial arms of example-robot-data that load as flexible-joint robots
#: (with the default locks above). ``kinova`` (its URDF has no finger joints),
#: ``ur3_gripper`` and ``ur5_gripper`` (their grippers are welded with fixed
#: joints) need no lock. example-robot-data's ``ur3`` loads the UR5 URDF (its
#: table maps the name to the UR5 loader); ``ur3_limited`` and ``ur3_gripper``
#: are UR3s.
SERIAL_ARMS: tuple[str, ...] = (
    "panda",
    "panda_collision",
    "ur3",
    "ur3_limited",
    "ur3_gripper",
    "ur5",
    "ur5_limited",
    "ur5_gripper",
    "ur10",
    "ur10_limited",
    "kinova",
    "z1",
    "talos_arm",
    "xarm7",
    "so100",
    "so101",
    "bravo7_gripper",
    "bravo7_no_ee",
    "bluevolta_bravo7_gripper",
    "bluevolta_bravo7_no_ee",
    "falcon_bravo7_gripper",
    "falcon_bravo7_no_ee",
    "double_pendulum",
    "double_pendulum_continuous",
    "double_pendulum_simple",
    "asr_twodof",
    "finger_edu",
)

#: Robots of example-robot-data that are not a serial arm, and why flexjoint does
#: not list them (they may still load: the constraint-motion controller is for
#: one arm with one tool).
NOT_SERIAL: dict[str, str] = {
    "baxter": "two arms and a head on one torso (a tree with three chains)",
    "b1_z1": "a quadruped carrying a Z1 arm (legs and arm in one tree)",
    "anymal_kinova": "a quadruped carrying a Kinova arm (legs and arm in one tree)",
    "allegro_left_hand": "a four-finger hand (a tree of four chains)",
    "allegro_right_hand": "a four-finger hand (a tree of four chains)",
    "iris": "a quadrotor without joints (not the paper's IRIS arm: use load_iris)",
}


def default_locks(name: str) -> tuple[str, ...]:
    """The joints locked by default on example-robot-data robot ``name`` (may be empty)."""
    return DEFAULT_LOCKS.get(name, ())


__all__ = ["DEFAULT_LOCKS", "NOT_SERIAL", "SERIAL_ARMS", "default_locks"]
