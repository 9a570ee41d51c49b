"""Reference trajectories with derivatives up to the 4th (assumption A2).

:class:`Polynomial` is a point-to-point move: order 5 (the paper's quintic,
zero velocity and acceleration at both ends, C^2 where it starts and stops) or
order 9 (also zero jerk and snap there, C^4 as A2 asks), constant afterwards.
:class:`Spline` interpolates samples with a quintic B-spline (C^4), or with
``rest=True`` a 9th-order one whose derivatives 1..4 vanish at both ends (C^4
also where it starts and stops, as a rest-to-rest task-space path needs).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from math import comb
from typing import Any

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

from flexjoint.controllers.errors import TrajectoryError

#: Number of derivatives returned by ``evaluate`` besides the value.
ORDER = 4


def _smoothstep_coefficients(order: int) -> np.ndarray:
    """Coefficients c_k of s(x) = sum_k c_k x^k, s(0)=0, s(1)=1, derivatives 1..m zero at ends."""
    m = (order - 1) // 2  # number of vanishing derivatives at each end
    # s(x) = x^(m+1) * sum_{j=0}^{m} C(m+j, j) (1-x)^j  (the classic smoothstep)
    coeffs = np.zeros(order + 1)
    for j in range(m + 1):
        c = comb(m + j, j)
        # expand (1-x)^j
        for i in range(j + 1):
            coeffs[m + 1 + i] += c * comb(j, i) * (-1) ** i
    return coeffs


def _floats(value: object, what: str, *, atleast_1d: bool = True) -> np.ndarray:
    """``value`` as a float array, or a :class:`TrajectoryError` naming it."""
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError(what)
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{what} must be numbers, got {value!r}") from None
    return np.atleast_1d(arr) if atleast_1d else arr


class Trajectory:
    """Base class: ``evaluate(t)`` gives an array (ORDER + 1, dim) of derivatives 0..4."""

    dim: int

    def kernel_form(self) -> dict[str, Any] | None:
        """The arrays by which the compiled controller evaluates this trajectory, or None.

        None (the default, and for any subclass that does not declare its own): the
        trajectory is evaluated in Python at each tick.
        """
        return None

    def evaluate(self, t: float) -> np.ndarray:
        """Value and derivatives 1..4 at time t [s], shape (5, dim)."""
        raise NotImplementedError

    def positions(self, times: np.ndarray) -> np.ndarray:
        """Values (N, dim) at each of ``times`` (N,) [s]: row 0 of :meth:`evaluate`."""
        times = np.asarray(times, dtype=float).reshape(-1)
        out = np.empty((times.size, self.dim))
        for i, t in enumerate(times.tolist()):
            out[i] = self.evaluate(t)[0]
        return out


@dataclass(frozen=True)
class Polynomial(Trajectory):
    """A rest-to-rest polynomial move from ``start`` to ``goal`` over ``duration``.

    Attributes
    ----------
    start, goal
        (dim,) positions [rad or m].
    duration
        Move time T [s] > 0; the trajectory holds ``goal`` for t > T and
        ``start`` for t < 0.
    order
        5 (quintic, the paper's default) or 9 (C^4).
    """

    start: Sequence[float] | np.ndarray
    goal: Sequence[float] | np.ndarray
    duration: float
    order: int = 5
    _exponents: np.ndarray = field(init=False, repr=False, compare=False)
    _derivative_rows: np.ndarray = field(init=False, repr=False, compare=False)
    _delta: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        start = _floats(self.start, "start")
        goal = _floats(self.goal, "goal")
        try:
            duration = float(self.duration)
        except (TypeError, ValueError):
            raise TrajectoryError(f"duration must be a number [s], got {self.duration!r}") from None
        object.__setattr__(self, "duration", duration)
        if start.shape != goal.shape or start.ndim != 1:
            raise TrajectoryError(f"start {start.shape} and goal {goal.shape} must be equal (dim,)")
        if not (np.all(np.isfinite(start)) and np.all(np.isfinite(goal))):
            raise TrajectoryError("start and goal must be finite")
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise TrajectoryError(f"duration must be finite and > 0 [s], got {self.duration!r}")
        if self.order not in (5, 9):
            raise TrajectoryError(f"order must be 5 (quintic) or 9 (C^4), got {self.order!r}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "goal", goal)
        coeffs = _smoothstep_coefficients(self.order)
        # rows[d, j]: coefficient of x^j in d^d s / dt^d  (x = t / T)
        rows = np.zeros((ORDER + 1, self.order + 1))
        for d in range(ORDER + 1):
            for k in range(d, self.order + 1):
                rows[d, k - d] = coeffs[k] * np.prod(np.arange(k - d + 1, k + 1)) / self.duration**d
        object.__setattr__(self, "_exponents", np.arange(self.order + 1, dtype=float))
        object.__setattr__(self, "_derivative_rows", rows)
        object.__setattr__(self, "_delta", goal - start)

    @property
    def dim(self) -> int:  # type: ignore[override]  # noqa: D102
        return int(np.asarray(self.start).size)

    def evaluate(self, t: float) -> np.ndarray:  # noqa: D102
        out = np.zeros((ORDER + 1, self.dim))
        if t <= 0:
            out[0] = self.start
            return out
        if t >= self.duration:
            out[0] = self.goal
            return out
        if t != t:  # NaN
            raise TrajectoryError(f"time must be a number [s], got {t!r}")
        powers = (t / self.duration) ** self._exponents
        out[:] = np.outer(self._derivative_rows @ powers, self._delta)
        out[0] += self.start
        return out

    def kernel_form(self) -> dict[str, Any] | None:
        """``{"kind": "polynomial", rows, start, goal, duration}`` (exactly a Polynomial only).

        ``rows[d, j]`` is the coefficient of ``(t/T)^j`` in ``d^d s / dt^d`` of the
        smoothstep ``s``; ``q(t) = start + s(t) (goal - start)``.
        """
        if type(self) is not Polynomial:  # a subclass may evaluate otherwise
            return None
        return {
            "kind": "polynomial",
            "rows": self._derivative_rows,
            "start": self.start,
            "goal": self.goal,
            "duration": float(self.duration),
        }

    def positions(self, times: np.ndarray) -> np.ndarray:  # noqa: D102
        times = np.asarray(times, dtype=float).reshape(-1)
        x = np.clip(times / self.duration, 0.0, 1.0)
        s = (x[:, None] ** self._exponents) @ self._derivative_rows[0]
        out = self.start + s[:, None] * self._delta
        out[times <= 0] = self.start
        out[times >= self.duration] = self.goal
        return out


class Spline(Trajectory):
    """A C^4 interpolating spline through samples, constant outside them.

    Parameters
    ----------
    times
        (N,) increasing sample times [s].
    values
        (N, dim) samples.
    rest
        False: a quintic B-spline with scipy's not-a-knot ends (C^4 inside the
        samples; at the first and last sample the derivatives jump to the
        constant extension's zeros). True: a 9th-order B-spline with derivatives
        1..4 zero at both ends, so the trajectory is C^4 everywhere (rest to rest).

    Notes
    -----
    Each polynomial piece is kept as Taylor coefficients at its left breakpoint,
    ``f(t) = sum_j D_j(x_i) (t - x_i)^j / j!``: :meth:`evaluate` is one small
    matmul and the compiled controller step evaluates the same pieces
    (:meth:`pieces`).
    """

    def __init__(self, times: np.ndarray, values: np.ndarray, *, rest: bool = False) -> None:
        times = _floats(times, "times", atleast_1d=False)
        values = _floats(values, "values", atleast_1d=False)
        if values.ndim == 1:
            values = values[:, None]
        if values.ndim != 2:
            raise TrajectoryError(f"values must be (N, dim), got shape {values.shape}")
        need = 10 if rest else 6
        if times.ndim != 1 or len(times) < need or values.shape[0] != len(times):
            raise TrajectoryError(
                f"need >= {need} sample times (N,) and values (N, dim), got "
                f"{times.shape}, {values.shape}"
            )
        if np.any(np.diff(times) <= 0):
            raise TrajectoryError("sample times must increase strictly")
        if not np.all(np.isfinite(values)):
            raise TrajectoryError("samples must be finite")
        self.times = times
        self.dim = values.shape[1]
        self.rest = bool(rest)
        degree = 9 if rest else 5
        if rest:
            still = [(d, np.zeros(self.dim)) for d in range(1, ORDER + 1)]
            self._spline: BSpline = make_interp_spline(
                times, values, k=degree, bc_type=(still, still)
            )
        else:
            self._spline = make_interp_spline(times, values, k=degree)
        self._ends = (values[0].copy(), values[-1].copy())
        knots = np.unique(self._spline.t)
        self._breaks = knots[(knots >= times[0]) & (knots < times[-1])]
        taylor = [self._spline(self._breaks)] + [
            self._spline.derivative(j)(self._breaks) for j in range(1, degree + 1)
        ]
        self._taylor = np.stack(taylor, axis=1)  # (pieces, degree + 1, dim)
        j = np.arange(degree + 1)
        shift = j[None, :] - np.arange(ORDER + 1)[:, None]  # j - d
        self._shift = np.clip(shift, 0, degree)
        self._mask = shift >= 0
        self._inv_fact = 1.0 / np.array([float(np.prod(np.arange(1, k + 1))) for k in j])
        self._powers = j.astype(float)

    @property
    def degree(self) -> int:
        """Polynomial degree of each piece: 5, or 9 with ``rest=True``."""
        return int(self._taylor.shape[1]) - 1

    def pieces(self) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints (P,) [s] and Taylor coefficients (P, degree + 1, dim) of the pieces.

        Row j of piece i is the j-th derivative at breakpoint i; the piece is
        ``sum_j taylor[i, j] (t - breaks[i])^j / j!`` on ``[breaks[i], breaks[i + 1])``.
        """
        return self._breaks.copy(), self._taylor.copy()

    def kernel_form(self) -> dict[str, Any] | None:
        """``{"kind": "spline", breaks, taylor (pieces x rows, dim), first, last, t0, t1}``.

        Its Taylor pieces (:meth:`pieces`) and the values held outside ``[t0, t1]``
        [s]; exactly a Spline only (None for a subclass).
        """
        if type(self) is not Spline:
            return None
        breaks, taylor = self.pieces()
        t0, t1 = float(self.times[0]), float(self.times[-1])
        return {
            "kind": "spline",
            "breaks": breaks,
            "taylor": taylor.reshape(-1, self.dim),
            "first": self.evaluate(t0)[0],
            "last": self.evaluate(t1)[0],
            "t0": t0,
            "t1": t1,
        }

    def evaluate(self, t: float) -> np.ndarray:  # noqa: D102
        if t <= self.times[0] or t >= self.times[-1]:
            out = np.zeros((ORDER + 1, self.dim))
            out[0] = self._ends[0] if t <= self.times[0] else self._ends[1]
            return out
        i = int(np.searchsorted(self._breaks, t, side="right")) - 1
        w = (t - self._breaks[i]) ** self._powers * self._inv_fact  # s^k / k!
        M = np.where(self._mask, w[self._shift], 0.0)  # M[d, j] = s^(j-d) / (j-d)!
        return M @ self._taylor[i]


__all__ = ["ORDER", "Polynomial", "Spline", "Trajectory"]
