"""Built-in constraint surfaces (sphere, plane, line) and user-defined ones."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexjoint.exceptions import ConstraintError
from flexjoint.system.constraints import Constraint, as_number, as_vector3


@dataclass(frozen=True)
class Sphere(Constraint):
    """``Phi(X) = |X - c|^2 - r^2`` [m^2]: the paper's circle when motion is planar.

    The multiplier lambda of this Phi has units [N/m]; the force on the end
    effector is ``2 (X - c) lambda`` [N].

    Attributes
    ----------
    center
        Centre c (3,) [m], world frame.
    radius
        r [m], > 0.
    """

    constant_hessian = True

    center: Any = (0.0, 0.0, 0.0)
    radius: float = 1.0
    _center_tuple: tuple[float, float, float] = field(init=False, repr=False, compare=False)
    _r2: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "center", as_vector3(self.center, "sphere center"))
        radius = as_number(self.radius, "sphere radius", positive=True)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "_center_tuple", tuple(self.center.tolist()))
        object.__setattr__(self, "_r2", self.radius**2)

    @property
    def dim(self) -> int:  # noqa: D102
        return 1

    def residual(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        d = X - self.center
        return np.array([d @ d - self.radius**2])

    def gradient(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return (2.0 * (X - self.center))[None, :]

    def hessian(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return 2.0 * np.eye(3)[None, :, :]

    def stabilized_terms(  # noqa: D102
        self, X: np.ndarray, Jp: np.ndarray, Xd: np.ndarray, acc: np.ndarray, rate: float
    ) -> tuple[np.ndarray, np.ndarray]:
        # Phi = d.d - r^2, J = 2 d^T Jp, J' q' = 2 (Xd.Xd + d.acc), J q' = 2 d.Xd.
        # Python floats: for 3-vectors they beat numpy's per-call overhead.
        x, y, z = X.tolist()
        cx, cy, cz = self._center_tuple
        dx, dy, dz = x - cx, y - cy, z - cz
        vx, vy, vz = Xd.tolist()
        ax, ay, az = acc.tolist()
        gamma = (
            2.0 * (vx * vx + vy * vy + vz * vz + dx * ax + dy * ay + dz * az)
            + (4.0 * rate) * (dx * vx + dy * vy + dz * vz)
            + (rate * rate) * (dx * dx + dy * dy + dz * dz - self._r2)
        )
        return np.dot((dx + dx, dy + dy, dz + dz), Jp)[None, :], np.array([gamma])

    def quadratic_form(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # noqa: D102
        return self.center, 2.0 * np.eye(3)[None], np.zeros((1, 3)), np.array([-self._r2])

    def describe(self) -> dict[str, Any]:  # noqa: D102
        return {**super().describe(), "center": self.center.tolist(), "radius": self.radius}


@dataclass(frozen=True)
class Plane(Constraint):
    """``Phi(X) = n . (X - p)`` [m], n the unit normal.

    lambda is then the normal force [N] along n.

    Attributes
    ----------
    point
        A point p on the plane (3,) [m], world frame.
    normal
        Normal n (3,), normalised on construction.
    """

    constant_hessian = True

    point: Any = (0.0, 0.0, 0.0)
    normal: Any = (0.0, 0.0, 1.0)
    _normal_tuple: tuple[float, float, float] = field(init=False, repr=False, compare=False)
    _point_tuple: tuple[float, float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "point", as_vector3(self.point, "plane point"))
        nrm = as_vector3(self.normal, "plane normal")
        length = float(np.linalg.norm(nrm))
        if length < 1e-12:
            raise ConstraintError(f"plane normal must be non-zero, got {self.normal!r}")
        object.__setattr__(self, "normal", nrm / length)
        object.__setattr__(self, "_normal_tuple", tuple(self.normal.tolist()))
        object.__setattr__(self, "_point_tuple", tuple(self.point.tolist()))

    @property
    def dim(self) -> int:  # noqa: D102
        return 1

    def residual(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return np.array([self.normal @ (X - self.point)])

    def gradient(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.normal[None, :].copy()

    def hessian(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return np.zeros((1, 3, 3))

    def stabilized_terms(  # noqa: D102
        self, X: np.ndarray, Jp: np.ndarray, Xd: np.ndarray, acc: np.ndarray, rate: float
    ) -> tuple[np.ndarray, np.ndarray]:
        # linear Phi: J' q' = n.acc, no Hessian term; Python floats for 3-vectors
        nx, ny, nz = self._normal_tuple
        x, y, z = X.tolist()
        px, py, pz = self._point_tuple
        vx, vy, vz = Xd.tolist()
        ax, ay, az = acc.tolist()
        gamma = (
            nx * ax
            + ny * ay
            + nz * az
            + (2.0 * rate) * (nx * vx + ny * vy + nz * vz)
            + (rate * rate) * (nx * (x - px) + ny * (y - py) + nz * (z - pz))
        )
        return np.dot(self._normal_tuple, Jp)[None, :], np.array([gamma])

    def quadratic_form(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # noqa: D102
        return self.point, np.zeros((1, 3, 3)), self.normal[None].copy(), np.zeros(1)

    def describe(self) -> dict[str, Any]:  # noqa: D102
        return {**super().describe(), "point": self.point.tolist(), "normal": self.normal.tolist()}


@dataclass(frozen=True)
class Line(Constraint):
    """The point stays on a straight line: two plane constraints [m].

    Attributes
    ----------
    point
        A point p on the line (3,) [m], world frame.
    direction
        Line direction (3,), normalised on construction.
    """

    constant_hessian = True

    point: Any = (0.0, 0.0, 0.0)
    direction: Any = (1.0, 0.0, 0.0)
    _basis: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "point", as_vector3(self.point, "line point"))
        d = as_vector3(self.direction, "line direction")
        length = float(np.linalg.norm(d))
        if length < 1e-12:
            raise ConstraintError(f"line direction must be non-zero, got {self.direction!r}")
        d = d / length
        object.__setattr__(self, "direction", d)
        helper = np.eye(3)[int(np.argmin(np.abs(d)))]
        e1 = np.cross(d, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(d, e1)
        object.__setattr__(self, "_basis", np.vstack([e1, e2]))

    @property
    def dim(self) -> int:  # noqa: D102
        return 2

    def residual(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._basis @ (X - self.point)

    def gradient(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._basis.copy()

    def hessian(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return np.zeros((2, 3, 3))

    def stabilized_terms(  # noqa: D102
        self, X: np.ndarray, Jp: np.ndarray, Xd: np.ndarray, acc: np.ndarray, rate: float
    ) -> tuple[np.ndarray, np.ndarray]:
        drift = acc + (2.0 * rate) * Xd + (rate * rate) * (X - self.point)
        return self._basis @ Jp, self._basis @ drift

    def quadratic_form(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # noqa: D102
        return self.point, np.zeros((2, 3, 3)), self._basis.copy(), np.zeros(2)

    def describe(self) -> dict[str, Any]:  # noqa: D102
        return {
            **super().describe(),
            "point": self.point.tolist(),
            "direction": self.direction.tolist(),
        }


@dataclass(frozen=True)
class UserConstraint(Constraint):
    """A user-defined ``Phi(X)`` with its gradient, and optionally its Hessian.

    Without ``hess`` the Hessian is the central finite difference of ``grad``
    with step ``fd_step`` [m] (error O(fd_step^2)).

    Attributes
    ----------
    fun
        ``X (3,) -> Phi (dim,)``.
    grad
        ``X (3,) -> dPhi/dX (dim, 3)``.
    hess
        ``X (3,) -> (dim, 3, 3)`` or None.
    dimension
        Number of scalar constraints.
    fd_step
        Finite-difference step for the Hessian fallback [m].
    """

    fun: Callable[[np.ndarray], Any] = field(default=lambda X: np.zeros(1))
    grad: Callable[[np.ndarray], Any] = field(default=lambda X: np.zeros((1, 3)))
    hess: Callable[[np.ndarray], Any] | None = None
    dimension: int = 1
    fd_step: float = 1e-5

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (
            isinstance(self.dimension, int)
            and not isinstance(self.dimension, bool)
            and self.dimension >= 1
        ):
            raise ConstraintError(f"dimension must be an int >= 1, got {self.dimension!r}")
        for name in ("fun", "grad"):
            if not callable(getattr(self, name)):
                raise ConstraintError(
                    f"UserConstraint needs callables fun(X) and grad(X); {name} is "
                    f"{getattr(self, name)!r}"
                )
        if self.hess is not None and not callable(self.hess):
            raise ConstraintError(
                f"UserConstraint hess must be a callable or None, got {self.hess!r}"
            )
        step = as_number(self.fd_step, "UserConstraint fd_step", positive=True)
        object.__setattr__(self, "fd_step", step)

    @property
    def dim(self) -> int:  # noqa: D102
        return self.dimension

    def _checked(self, value: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
        try:
            arr = np.asarray(value, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ConstraintError(
                f"user constraint {what} must return numbers of shape {shape}, got {value!r}"
            ) from None
        if arr.size != int(np.prod(shape)):
            raise ConstraintError(
                f"user constraint {what} must have shape {shape}, got {arr.size} values"
            )
        arr = arr.reshape(shape)
        if not np.all(np.isfinite(arr)):
            raise ConstraintError(f"user constraint {what} returned non-finite values {arr}")
        return arr

    def residual(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._checked(self.fun(X), (self.dim,), "fun(X)")

    def gradient(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        return self._checked(self.grad(X), (self.dim, 3), "grad(X)")

    def hessian(self, X: np.ndarray) -> np.ndarray:  # noqa: D102
        if self.hess is not None:
            return self._checked(self.hess(X), (self.dim, 3, 3), "hess(X)")
        h = self.fd_step
        H = np.empty((self.dim, 3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = h
            H[:, :, j] = (self.gradient(X + e) - self.gradient(X - e)) / (2 * h)
        return 0.5 * (H + H.transpose(0, 2, 1))
