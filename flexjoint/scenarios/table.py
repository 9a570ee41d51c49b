"""A table under the tool: a plane through a frame's position at a configuration."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..constraints import Plane
from ..robot import FlexibleJointRobot


def frame_position(robot: FlexibleJointRobot, frame: str, q: np.ndarray) -> np.ndarray:
    """Position (3,) [m] of ``frame`` in the world frame at configuration ``q`` (n,) [rad]."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
    return np.array(data.oMf[robot.frame_id(frame)].translation)


def table_under(
    robot: FlexibleJointRobot,
    frame: str,
    q: np.ndarray,
    normal: Sequence[float] = (0.0, 0.0, 1.0),
) -> tuple[Plane, np.ndarray]:
    """The plane on ``frame`` through its position at ``q`` [rad], and that point (3,) [m].

    ``normal`` (3,) is in the world frame (default: a horizontal table).
    """
    point = frame_position(robot, frame, q)
    return Plane(frame, point, normal), point


__all__ = ["frame_position", "table_under"]
