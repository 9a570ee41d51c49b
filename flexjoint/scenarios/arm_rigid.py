"""Rigid joints of an any-arm run (``--rigid``): the names checked, the drives made rigid."""

from __future__ import annotations

from collections.abc import Sequence

from flexjoint.model.errors import UnknownNameError
from flexjoint.model.robot import FlexibleJointRobot


def rigid_joints(robot: FlexibleJointRobot, rigid: str | Sequence[str]) -> tuple[str, ...]:
    """The ``--rigid`` joint names, parsed (``"a,b"`` or a list) and checked against the robot.

    Raises
    ------
    UnknownNameError
        A name that is not one of the robot's joints (the message lists them).
    """
    if isinstance(rigid, str):
        names = [s.strip() for s in rigid.split(",")] if rigid.strip() else []
        if "" in names:
            raise UnknownNameError(
                f"rigid joints {rigid!r} has an empty name; give joint names separated by "
                f"commas, from {list(robot.joint_names)}"
            )
    else:
        names = list(rigid)
    for name in names:
        if not isinstance(name, str) or name not in robot.joint_names:
            raise UnknownNameError(
                f"rigid joint {name!r} is not a joint of {robot.name!r}; its joints are "
                f"{list(robot.joint_names)}"
            )
    if len(set(names)) != len(names):
        raise UnknownNameError(f"rigid joints {names} name a joint twice")
    return tuple(names)


def with_rigid(robot: FlexibleJointRobot, names: Sequence[str]) -> FlexibleJointRobot:
    """``robot`` with the joints ``names`` rigid (no spring): ``Drives.with_rigid``.

    docs/rigid_joints.md; ``robot`` itself when ``names`` is empty.
    """
    if not names:
        return robot
    return robot.with_drives(robot.drives.with_rigid(list(names)))


__all__ = ["rigid_joints", "with_rigid"]
