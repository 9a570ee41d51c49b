"""Trajectory values and derivatives 0..4, computed the slow, obvious way.

:func:`polynomial_reference` solves for the smoothstep polynomial from its
boundary conditions (a linear system in the monomial coefficients) and
differentiates it term by term; :func:`spline_reference` evaluates SciPy's
B-spline and its derivative B-splines. Outside the move (``t <= 0``, ``t >= T``;
before the first or after the last sample) the value is held and every
derivative is zero.
"""

from __future__ import annotations

from fractions import Fraction
from math import factorial

import numpy as np

from flexjoint.controllers.trajectories import Polynomial, Spline

DERIVATIVES = 4  # besides the value: rows 1..4 of evaluate()


def _falling(k: int, d: int) -> int:
    """k (k - 1) ... (k - d + 1): the factor d/dx^d brings down from x^k (0 when k < d)."""
    return factorial(k) // factorial(k - d) if k >= d else 0


def smoothstep(order: int) -> np.ndarray:
    """Coefficients c_0..c_order of s(x): s(0) = 0, s(1) = 1, s^(d)(0) = s^(d)(1) = 0, d <= m.

    ``m = (order - 1) / 2`` derivatives vanish at each end: order + 1 linear
    conditions on the coefficients, solved exactly in rational numbers (Gauss-Jordan).
    """
    m = (order - 1) // 2
    rows: list[list[Fraction]] = []
    for d in range(m + 1):
        at_0 = [Fraction(_falling(k, d) if k == d else 0) for k in range(order + 1)]
        at_1 = [Fraction(_falling(k, d)) for k in range(order + 1)]
        rows.append([*at_0, Fraction(0)])
        rows.append([*at_1, Fraction(1 if d == 0 else 0)])
    size = order + 1
    for col in range(size):
        pivot = next(r for r in range(col, size) if rows[r][col] != 0)
        rows[col], rows[pivot] = rows[pivot], rows[col]
        rows[col] = [value / rows[col][col] for value in rows[col]]
        for r in range(size):
            if r != col and rows[r][col] != 0:
                f = rows[r][col]
                rows[r] = [a - f * b for a, b in zip(rows[r], rows[col], strict=True)]
    return np.array([float(row[-1]) for row in rows])


def polynomial_reference(p: Polynomial, t: float) -> np.ndarray:
    """``p.evaluate(t)`` (5, dim) from the boundary conditions, term by term."""
    T = p.duration
    start, goal = np.asarray(p.start, dtype=float), np.asarray(p.goal, dtype=float)
    out = np.zeros((DERIVATIVES + 1, start.size))
    if t <= 0:
        out[0] = start
        return out
    if t >= T:
        out[0] = goal
        return out
    c = smoothstep(p.order)
    x = t / T
    for d in range(DERIVATIVES + 1):
        s = sum(c[k] * _falling(k, d) * x ** (k - d) for k in range(d, len(c)))
        out[d] = (start if d == 0 else 0.0) + (goal - start) * s / T**d
    return out


def spline_reference(s: Spline, t: float) -> np.ndarray:
    """``s.evaluate(t)`` (5, dim) through SciPy's B-spline and its derivatives."""
    spline = s._spline  # the SciPy BSpline the Spline was built on
    out = np.zeros((DERIVATIVES + 1, s.dim))
    if t <= s.times[0] or t >= s.times[-1]:
        out[0] = spline(s.times[0] if t <= s.times[0] else s.times[-1])
        return out
    out[0] = spline(t)
    for d in range(1, DERIVATIVES + 1):
        out[d] = spline.derivative(d)(t)
    return out


__all__ = ["polynomial_reference", "smoothstep", "spline_reference"]
