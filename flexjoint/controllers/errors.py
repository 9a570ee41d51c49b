"""The errors of gains, their design and the references (each a ControllerError).

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import ControllerError, FlexJointError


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


class TrajectoryError(FlexJointError):
    """A reference trajectory is invalid or leaves the reachable set."""


__all__ = ["GainError", "NoGainsError", "TrajectoryError"]
