"""The flexjoint exception hierarchy.

Every error that flexjoint raises on purpose derives from :class:`FlexJointError`,
so a caller can catch one type. Messages name the bad value and the fix.
"""

from __future__ import annotations

from typing import Any


class FlexJointError(Exception):
    """Base class of every flexjoint error.

    Attributes
    ----------
    log
        When the error stopped a simulation: the :class:`~flexjoint.loop.runlog.RunLog`
        of every tick computed before it (status ``"failed"``); else None.
    time
        Simulated time [s] at which that simulation stopped; else None.
    reason
        One line saying why it stopped; else None.
    """

    log: Any = None
    time: float | None = None
    reason: str | None = None


class RobotModelError(FlexJointError):
    """A robot description (URDF, example-robot-data name) cannot be used."""


class DriveError(FlexJointError):
    """Drive parameters (rotor inertia, damping, stiffness) are invalid."""


class ConstraintError(FlexJointError):
    """A constraint is ill-defined or cannot be satisfied."""


class SimulationError(FlexJointError):
    """A simulation could not be run or continued."""


class DivergenceError(SimulationError):
    """A simulation diverged; the run log up to that point is kept in ``log``."""

    def __init__(self, message: str, *, time: float, signal: str, log: Any = None):
        super().__init__(message)
        self.time = time
        self.signal = signal
        self.log = log
        self.reason = message


class SimulationInterrupted(KeyboardInterrupt):
    """A simulation stopped by Ctrl-C (or a ``KeyboardInterrupt`` from a callback).

    It is a ``KeyboardInterrupt`` (not an ``Exception``), so ``except Exception``
    does not swallow Ctrl-C; it carries what was computed.

    Attributes
    ----------
    log
        The :class:`~flexjoint.loop.runlog.RunLog` of every tick computed before the
        interrupt (``metadata["status"] == "interrupted"``).
    time
        Simulated time [s] reached.
    reason
        ``"interrupted (KeyboardInterrupt)"``.
    """

    def __init__(self, message: str, *, time: float, log: Any = None):
        super().__init__(message)
        self.time = time
        self.log = log
        self.reason = message


class ControllerError(FlexJointError):
    """A controller is misconfigured (gains, shapes, model)."""


class AssumptionWarning(UserWarning):
    """flexjoint assumed what the input did not say, or left out what it does not use.

    Generic drives for a URDF without any, an inertia moved to the nearest physical
    one, a missing mesh drawn as a box, URDF content not used by the run. The message
    names what was assumed and how to say it instead. Not an error: nothing is refused.
    """


__all__ = [
    "AssumptionWarning",
    "ConstraintError",
    "ControllerError",
    "DivergenceError",
    "DriveError",
    "FlexJointError",
    "RobotModelError",
    "SimulationError",
    "SimulationInterrupted",
]
