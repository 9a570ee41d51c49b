"""A table under the tool in one call: a plane through a frame's position at a configuration."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import RobotModelError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.system.shapes import Plane


def frame_position(robot: FlexibleJointRobot, frame: str | int, q: np.ndarray) -> np.ndarray:
    """Position (3,) [m] of ``frame`` in the world frame at configuration ``q`` (n,) [rad].

    Raises
    ------
    RobotModelError
        ``robot`` is not a robot, or ``q`` has the wrong shape or is not finite.
    UnknownNameError
        ``frame`` does not exist (the message lists the robot's frames).
    """
    if not isinstance(robot, FlexibleJointRobot):
        raise RobotModelError(
            f"robot must be a FlexibleJointRobot (e.g. from load_example_robot), got "
            f"{type(robot).__name__}"
        )
    fid = robot.frame_id(frame)
    q = robot.check_q(q, "q (the configuration the table is put under)")
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return np.array(data.oMf[fid].translation)


def table_under(
    robot: FlexibleJointRobot,
    frame: str | int,
    q: np.ndarray,
    normal: Sequence[float] = (0.0, 0.0, 1.0),
) -> tuple[Plane, np.ndarray]:
    """A table (a :class:`~flexjoint.system.Plane` on ``frame``) through the frame at ``q``.

    Parameters
    ----------
    robot
        The robot whose ``frame`` touches the table.
    frame
        The constrained frame (name or index), e.g. ``"panda_hand_tcp"``.
    q
        Configuration (n,) [rad] at which ``frame`` is on the table.
    normal
        The table's normal (3,), world frame (default: a horizontal table, z up).

    Returns
    -------
    plane, point
        The constraint, and the frame's position (3,) [m] at ``q`` (a point on the table).

    Examples
    --------
    >>> table, p = table_under(robot, "panda_hand_tcp", q0)  # doctest: +SKIP
    >>> system = ConstrainedRobot(robot, table, q_ref=q0)  # doctest: +SKIP
    """
    point = frame_position(robot, frame, q)
    return Plane(frame, point, normal), point


__all__ = ["frame_position", "table_under"]
