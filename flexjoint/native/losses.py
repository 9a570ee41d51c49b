"""Friction and torque limits handed to the plant kernel (plant.hpp, friction.hpp).

Only what the robot has is set, so a robot without friction or limits runs the
kernel's frictionless equations unchanged (docs/friction.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np


def native_losses(kernel: Any, robot: Any) -> None:
    """Give a ``_native_kernels.Plant`` the robot's link friction, motor friction and limits."""
    if robot.has_link_friction:
        kernel.set_link_friction(robot.link_damping, robot.link_coulomb, robot.link_friction_width)
    if robot.has_motor_friction:
        kernel.set_motor_friction(*robot.motor_friction_arrays)
    if np.any(np.isfinite(robot.torque_limit)):
        kernel.set_torque_limit(robot.torque_limit)


def link_friction_arrays(robot: Any) -> dict[str, Any]:
    """The motion stage's NativeSpec arrays of the model's link friction (empty without one)."""
    if not robot.has_link_friction:
        return {}
    return {
        "link_damping": robot.link_damping,
        "link_coulomb": robot.link_coulomb,
        "link_width": float(robot.link_friction_width),
    }


__all__ = ["link_friction_arrays", "native_losses"]
