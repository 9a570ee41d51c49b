"""The errors of the robot layer beyond the common ones.

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import RobotModelError, SimulationError


class UnknownNameError(RobotModelError, KeyError):
    """A joint or frame name does not exist in the model."""

    def __str__(self) -> str:  # KeyError would repr() the message
        return str(self.args[0]) if self.args else ""


class AmbiguousNameError(RobotModelError):
    """A name (e.g. a frame's) matches several elements; the message lists how to pick one."""


class TorqueLimitError(SimulationError):
    """A motor's torque limit is below the gravity torque its joint must hold at the start."""


__all__ = ["AmbiguousNameError", "TorqueLimitError", "UnknownNameError"]
