"""The errors of a robot off, or singular on, its constraints (each a ConstraintError).

Each derives from :class:`~flexjoint.exceptions.FlexJointError`; the common ones
(caught around loading and :func:`~flexjoint.loop.simulation.simulate`) are in
:mod:`flexjoint.exceptions` and at the top level.
"""

from __future__ import annotations

from flexjoint.exceptions import ConstraintError


class UnreachableConstraintError(ConstraintError):
    """Newton's method could not put the arm on the constraint."""


class SingularConstraintError(ConstraintError):
    """The constraint Jacobian has lost rank (e.g. elbow straight on a circle)."""


class OffConstraintError(ConstraintError):
    """A configuration that must lie on the constraint does not."""


__all__ = ["OffConstraintError", "SingularConstraintError", "UnreachableConstraintError"]
