"""The default integrator, ``integrator="auto"``: chosen per plant by accuracy per cost.

docs/integrators.md gives the rule and the measurements behind it
(``benchmarks/bench_integrators.py``, every arm of docs/arms.md and IRIS's scenarios). In
short: the plant's Jacobian ``df/dx`` at the start (central differences, the input held at
zero) gives its modes ``lambda_i``. The rule takes rk8 (the fixed-step order-8 formula of
DOP853) with the fewest equal steps ``h`` per control period such that every lightly damped
mode (``|Im| >= |Re|``) is resolved, ``|lambda_i| h <= 1.5`` (:data:`ACCURACY`), and every
well damped mode beyond that is damped by the step, ``|R(lambda_i h)| <= 0.1``
(:data:`DECAY`; ``R`` the method's amplification, :func:`amplification`). Both bounds are
calibrated on the benchmark: with them every arm's link angles stay within 1e-9 rad of a
fine run. Where that takes more than :data:`MAX_EVALUATIONS` derivative evaluations a
period, or the Jacobian cannot be formed, the fallback is dopri5 with ``rtol`` 1e-10,
``atol`` 1e-12 (its step control finds a stable step by itself), and the choice says why.

rk4 is not a candidate: on IRIS (modes <= 100 1/s) one RK4 step a tick is 5e-8 rad off
over 3 s although the modes say it should do, and on a stiff real mode its amplification
never falls below 0.27 (docs/integrators.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.plant.integrators import RK8_A, RK8_B

#: ``|lambda| h`` up to which each fixed-step method stays accurate on a lightly damped mode.
ACCURACY: dict[str, float] = {"rk8": 1.5, "rk4": 0.3}
#: Largest amplification ``|R(lambda h)|`` accepted on a well damped mode.
DECAY = 0.1
#: The methods the rule chooses among (see the module's docstring for rk4).
METHODS: tuple[str, ...] = ("rk8",)
#: Derivative evaluations per control period beyond which dopri5 is chosen instead.
MAX_EVALUATIONS = 400
#: The fallback's tolerances.
FALLBACK_RTOL, FALLBACK_ATOL = 1e-10, 1e-12
#: Relative step of the central differences of the Jacobian.
JACOBIAN_STEP = 1e-7
_RK4_A = np.array([[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]], dtype=float)
_RK4_B = np.array([1, 2, 2, 1], dtype=float) / 6
#: Each fixed-step method's tableau (A, B).
TABLEAUS: dict[str, tuple[np.ndarray, np.ndarray]] = {
    "rk8": (RK8_A, RK8_B),
    "rk4": (_RK4_A, _RK4_B),
}


@dataclass(frozen=True)
class IntegratorChoice:
    """What ``integrator="auto"`` chose for one run, and why.

    Attributes
    ----------
    method
        ``"rk8"``, ``"rk4"`` or ``"dopri5"``.
    max_step
        The step [s]: the control period over ``steps``; dopri5: the period.
    steps
        Equal steps per control period (dopri5: 0, its own).
    fastest
        The largest ``|lambda|`` of the plant's modes at the start [1/s] (nan if unknown).
    reason
        One sentence: the rule's outcome.
    """

    method: str
    max_step: float
    steps: int
    fastest: float
    reason: str

    def record(self) -> dict[str, Any]:
        """The choice as metadata (plain types)."""
        return {
            "method": self.method,
            "steps": self.steps,
            "fastest_mode": self.fastest,
            "reason": self.reason,
        }


def amplification(method: str, z: np.ndarray) -> np.ndarray:
    """``R(z) = 1 + z b^T (I - z A)^-1 1`` of ``method``'s tableau at each ``z`` (complex)."""
    A, b = TABLEAUS[method]
    s = b.size
    ones = np.ones(s)
    return np.array([1 + zi * b @ np.linalg.solve(np.eye(s) - zi * A, ones) for zi in z])


def plant_modes(derivative: Any, x: np.ndarray, n: int) -> np.ndarray:
    """Eigenvalues [1/s] of ``d derivative(x, 0) / dx`` by central differences."""
    u = np.zeros(n)
    J = np.empty((x.size, x.size))
    for j in range(x.size):
        e = JACOBIAN_STEP * max(1.0, abs(float(x[j])))
        up, down = x.copy(), x.copy()
        up[j] += e
        down[j] -= e
        J[:, j] = (derivative(up, u) - derivative(down, u)) / (2 * e)
    return np.asarray(np.linalg.eigvals(J))


def fixed_steps_for(method: str, modes: np.ndarray, period: float) -> int:
    """Fewest equal steps per ``period`` [s] that meet the accuracy and decay rule on ``modes``.

    A mode is met when ``|lambda| h <= ACCURACY[method]`` (resolved), or, for a well
    damped one (``|Im| < |Re|``), when ``|R(lambda h)| <= DECAY`` (a stiff mode that the
    step does not resolve but damps).
    """
    c = ACCURACY[method]
    lightly = np.abs(modes.imag) >= np.abs(modes.real)
    fast = float(np.max(np.abs(modes[lightly]), initial=0.0))
    steps = max(1, math.ceil(fast * period / c - 1e-12))
    damped = modes[~lightly]
    limit = MAX_EVALUATIONS // TABLEAUS[method][1].size + 1
    while steps <= limit:
        h = period / steps
        stiff = damped[np.abs(damped) * h > c]
        if stiff.size == 0 or np.all(np.abs(amplification(method, stiff * h)) <= DECAY):
            return steps
        steps += 1
    return steps


def choose_integrator(plant: Any, x: np.ndarray, period: float) -> IntegratorChoice:
    """The integrator of ``integrator="auto"`` for ``plant`` from state ``x`` at ``period`` [s]."""
    try:
        modes = plant_modes(plant.derivative, np.asarray(x, dtype=float), plant.n)
    except Exception as exc:  # noqa: BLE001 -- any failure: the fallback, said
        return _fallback(period, math.nan, f"the plant's Jacobian at the start failed ({exc})")
    if not np.all(np.isfinite(modes)):
        return _fallback(period, math.nan, "the plant's Jacobian at the start is not finite")
    fastest = float(np.max(np.abs(modes), initial=0.0))
    best: tuple[int, str, int] | None = None
    for method in METHODS:
        steps = fixed_steps_for(method, modes, period)
        cost = steps * TABLEAUS[method][1].size
        if cost <= MAX_EVALUATIONS and (best is None or cost < best[0]):
            best = (cost, method, steps)
    if best is None:
        return _fallback(
            period,
            fastest,
            f"the fastest mode ({fastest:.3g} 1/s) takes {' and '.join(METHODS)} more than "
            f"{MAX_EVALUATIONS} derivatives a period",
        )
    cost, method, steps = best
    reason = (
        f"{method}, {steps} step{'s' if steps > 1 else ''} a period: the fewest derivatives "
        f"({cost} a period) that resolve the plant's modes at the start (fastest "
        f"{fastest:.3g} 1/s; docs/integrators.md)"
    )
    return IntegratorChoice(method, period / steps, steps, fastest, reason)


def _fallback(period: float, fastest: float, why: str) -> IntegratorChoice:
    reason = f"dopri5 (rtol {FALLBACK_RTOL:g}, atol {FALLBACK_ATOL:g}): {why}"
    return IntegratorChoice("dopri5", period, 0, fastest, reason)


__all__ = [
    "ACCURACY",
    "DECAY",
    "FALLBACK_ATOL",
    "FALLBACK_RTOL",
    "MAX_EVALUATIONS",
    "METHODS",
    "IntegratorChoice",
    "amplification",
    "choose_integrator",
    "fixed_steps_for",
    "plant_modes",
]
