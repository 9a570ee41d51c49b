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


class UnknownNameError(RobotModelError, KeyError):
    """A joint or frame name does not exist in the model."""

    def __str__(self) -> str:  # KeyError would repr() the message
        return str(self.args[0]) if self.args else ""


class AmbiguousNameError(RobotModelError):
    """A name (e.g. a frame's) matches several elements; the message lists how to pick one."""


class DriveError(FlexJointError):
    """Drive parameters (rotor inertia, damping, stiffness) are invalid."""


class ConstraintError(FlexJointError):
    """A constraint is ill-defined or cannot be satisfied."""


class UnreachableConstraintError(ConstraintError):
    """Newton's method could not put the arm on the constraint."""


class SingularConstraintError(ConstraintError):
    """The constraint Jacobian has lost rank (e.g. elbow straight on a circle)."""


class OffConstraintError(ConstraintError):
    """A configuration that must lie on the constraint does not."""


class SimulationError(FlexJointError):
    """A simulation could not be run or continued."""


class TorqueLimitError(SimulationError):
    """A motor's torque limit is below the gravity torque its joint must hold at the start."""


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


class FileWriteError(FlexJointError):
    """A file could not be written; the previous file at that path (if any) is intact.

    Attributes
    ----------
    path
        The file (or folder) that could not be written.
    """

    def __init__(self, message: str, *, path: Any = None):
        super().__init__(message)
        self.path = path


class RunLogError(FlexJointError):
    """A run log file is damaged, of another format version, or inconsistent."""


class ControllerError(FlexJointError):
    """A controller is misconfigured (gains, shapes, model)."""


class GainError(ControllerError):
    """Controller gains have the wrong shape or sign, or violate Lemma 1."""


class NoGainsError(GainError):
    """No gains meet the margin at the period: the joint, the loop and the physical cause.

    Attributes
    ----------
    joint
        The joint whose loop has no stable gains.
    loop
        ``"torque"``, ``"motion"``, ``"joint"`` (the sampled check), ``"joint (Lemma 1)"`` or
        ``"whole sampled"`` (the coupled loop).
    causes
        One line per physical cause found (docs/gain_design.md, "When no gains exist").
    below
        The period [s] below which the spring mode named is below the Nyquist rate
        (None: no such cause).
    """

    def __init__(
        self,
        message: str,
        joint: str = "",
        loop: str = "",
        causes: tuple[str, ...] = (),
        below: float | None = None,
    ) -> None:
        super().__init__(message)
        self.joint, self.loop, self.causes, self.below = joint, loop, tuple(causes), below


class EstimatorError(ControllerError):
    """An estimator's settings do not fit its sensors, its delay or the controller's model."""


class TrajectoryError(FlexJointError):
    """A reference trajectory is invalid or leaves the reachable set."""


class ScenarioError(FlexJointError):
    """A named scenario does not exist or cannot be built."""


class ViewerError(FlexJointError):
    """The browser viewer cannot start or show what was asked."""


class NativeUnavailableError(FlexJointError):
    """``backend="native"`` was asked for, but the compiled kernels cannot run this case."""


class SensorError(FlexJointError):
    """Sensor settings (noise, resolution, bandwidth, delay) are not physical or do not fit."""


class RosError(FlexJointError):
    """A ROS 2 node (``flexjoint ros-sim``, ``ros-control``) cannot start or run as asked."""


class RosUnavailableError(RosError):
    """The ROS 2 wheels (``rclpy`` and the message packages) are not installed."""


class SweepError(FlexJointError):
    """A parameter sweep (``flexjoint sweep``) cannot run: its spec, database or cluster."""


class SweepSpecError(SweepError):
    """A sweep spec is invalid: an unknown axis or option, bad bounds, an empty grid."""


class SweepStoreError(SweepError):
    """A sweep database cannot be used: unwritable, foreign, or of another spec."""


class SchedulerError(SweepError):
    """The Dask scheduler of a sweep cannot be reached (nothing was written)."""


class AssumptionWarning(UserWarning):
    """flexjoint assumed what the input did not say, or left out what it does not use.

    Generic drives for a URDF without any, an inertia moved to the nearest physical
    one, a missing mesh drawn as a box, URDF content not used by the run. The message
    names what was assumed and how to say it instead. Not an error: nothing is refused.
    """


__all__ = [
    "AmbiguousNameError",
    "AssumptionWarning",
    "ConstraintError",
    "ControllerError",
    "DivergenceError",
    "DriveError",
    "EstimatorError",
    "FileWriteError",
    "FlexJointError",
    "GainError",
    "NoGainsError",
    "NativeUnavailableError",
    "OffConstraintError",
    "RobotModelError",
    "RosError",
    "RosUnavailableError",
    "RunLogError",
    "ScenarioError",
    "SchedulerError",
    "SensorError",
    "SimulationError",
    "SimulationInterrupted",
    "SingularConstraintError",
    "SweepError",
    "SweepSpecError",
    "SweepStoreError",
    "TorqueLimitError",
    "TrajectoryError",
    "UnknownNameError",
    "UnreachableConstraintError",
    "ViewerError",
]
