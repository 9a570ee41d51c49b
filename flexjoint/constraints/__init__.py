"""End-effector constraints ``Phi(X) = 0`` on a point of a frame, eq. (4)."""

from .base import Constraint
from .shapes import Line, Plane, Sphere, UserConstraint

__all__ = ["Constraint", "Line", "Plane", "Sphere", "UserConstraint"]
