"""The constraint interface: ``Phi(X)``, its gradient and Hessian in the world frame."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.exceptions import ConstraintError


def as_vector3(value: Any, what: str) -> np.ndarray:
    """A finite float (3,) array, or a clear error."""
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError(what)
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = np.full(0, np.nan)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ConstraintError(f"{what} must be 3 finite numbers [m], got {value!r}")
    return arr


def as_number(value: Any, what: str, *, positive: bool = False, unit: str = "m") -> float:
    """A finite float (``> 0`` when ``positive``), or a :class:`ConstraintError` naming it."""
    try:
        if isinstance(value, (str, bytes, bool)):
            raise TypeError(what)
        number = float(value)
    except (TypeError, ValueError):
        raise ConstraintError(
            f"{what} must be a number [{unit}], got {value!r} ({type(value).__name__}); "
            f"e.g. {what.split()[-1]}=0.3"
        ) from None
    if not np.isfinite(number) or (positive and not number > 0):
        bound = "finite and > 0" if positive else "finite"
        raise ConstraintError(f"{what} must be {bound} [{unit}], got {value!r}")
    return number


def check_frame(frame: Any) -> None:
    """A constraint's frame: a non-empty name or a frame index (an int >= 0)."""
    if isinstance(frame, bool) or not (
        (isinstance(frame, str) and frame) or (isinstance(frame, (int, np.integer)) and frame >= 0)
    ):
        raise ConstraintError(
            f"a constraint's frame must be a frame name or a frame index (int >= 0), got "
            f"{frame!r}; e.g. Sphere('tool', radius=0.3)"
        )


@dataclass(frozen=True)
class Constraint(ABC):
    """A holonomic constraint ``Phi(X) = 0`` on the world position X of a frame origin.

    Subclasses give ``residual``, ``gradient`` and ``hessian``; the frame is
    any frame of the URDF (add a frame for a point off a link origin).

    Attributes
    ----------
    frame
        Name of the frame whose origin X [m] (world frame) is constrained, or its
        frame index (for a name used by several frames, see
        :meth:`~flexjoint.model.robot.FlexibleJointRobot.frame_id`).
    """

    frame: str | int

    def __post_init__(self) -> None:
        check_frame(self.frame)

    #: True when ``hessian(X)`` does not depend on X (it is then cached).
    constant_hessian = False

    @property
    @abstractmethod
    def dim(self) -> int:
        """Number of scalar constraints (kappa contribution)."""

    @abstractmethod
    def residual(self, X: np.ndarray) -> np.ndarray:
        """``Phi(X)`` (dim,)."""

    @abstractmethod
    def gradient(self, X: np.ndarray) -> np.ndarray:
        """``dPhi/dX`` (dim, 3), world frame."""

    @abstractmethod
    def hessian(self, X: np.ndarray) -> np.ndarray:
        """``d^2 Phi/dX^2`` (dim, 3, 3), world frame."""

    def stabilized_terms(
        self, X: np.ndarray, Jp: np.ndarray, Xd: np.ndarray, acc: np.ndarray, rate: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Jacobian rows and Baumgarte-stabilised drift of this constraint (plant hot path).

        Parameters
        ----------
        X
            World position of the point (3,) [m].
        Jp
            Linear rows of its world-aligned frame Jacobian (3, n) [m/rad].
        Xd
            Point velocity ``Jp q'`` (3,) [m/s].
        acc
            Point acceleration at zero joint acceleration, ``Jp' q'`` (3,) [m/s^2].
        rate
            Baumgarte rate w [1/s].

        Returns
        -------
        J : np.ndarray
            ``dPhi/dX Jp`` (dim, n).
        gamma : np.ndarray
            ``J' q' + 2 w J q' + w^2 Phi`` (dim,), so that ``J q'' = -gamma`` gives
            ``Psi'' + 2 w Psi' + w^2 Psi = 0``.
        """
        g = self.gradient(X)
        H = self.hessian(X)
        jdv = np.einsum("kij,i,j->k", H, Xd, Xd) + g @ acc
        return g @ Jp, jdv + (2.0 * rate) * (g @ Xd) + (rate * rate) * self.residual(X)

    def quadratic_form(
        self,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """``(anchor (3,), H (dim, 3, 3), g (dim, 3), c (dim,))`` or None.

        When given, ``Phi_k(X) = 1/2 d^T H_k d + g_k . d + c_k`` with
        ``d = X - anchor`` exactly; the compiled kernels (:mod:`flexjoint.native`)
        evaluate that form. None (the default) keeps this constraint on the
        Python path.
        """
        return None

    def describe(self) -> dict[str, Any]:
        """A JSON-ready description (used by run logs and the viewer)."""
        return {"type": type(self).__name__.lower(), "frame": self.frame, "dim": self.dim}
