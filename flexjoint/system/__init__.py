"""The system layer: a robot under end-effector constraints ``Phi(X) = 0``, eqs. (4)-(15).

* :mod:`.constrained_robot` -- :class:`ConstrainedRobot` (``Psi``, ``J_c``, ``J_c'``, the
  partition, ``L``, ``L'`` and the reduced terms);
* :mod:`.constraints`, :mod:`.shapes` -- :class:`Constraint` and the built-in surfaces;
* :mod:`.sigma` -- Newton's method for eq. (10); :mod:`.regressors` -- ``Y`` of eq. (21);
* :mod:`.projected` -- the projected model the estimators use.
"""

from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.system.constraints import Constraint
from flexjoint.system.errors import (
    OffConstraintError,
    SingularConstraintError,
    UnreachableConstraintError,
)
from flexjoint.system.shapes import Line, Plane, Sphere, UserConstraint

__all__ = [
    "ConstrainedRobot",
    "Constraint",
    "Line",
    "OffConstraintError",
    "Plane",
    "SingularConstraintError",
    "Sphere",
    "UnreachableConstraintError",
    "UserConstraint",
]
