"""Integrate the plant between control ticks with the input held (zero-order hold).

``"rk4"``: fixed-step classical Runge-Kutta, at most ``max_step`` [s] per step
(the interval is split into equal steps). ``"rk8"``: the same with the fixed-step
order-8 formula of Dormand-Prince DOP853 (12 stages a step; SciPy's tableau), for
steps of a whole control period or so: at equal accuracy it takes a few times fewer
derivative evaluations than RK4 on a stiffly sprung arm (benchmarks/README.md, native loop).
``"adaptive"``: SciPy's DOP853 with
``rtol``/``atol``, restarted at every tick because the input jumps there.
``"dopri5"``: the Dormand-Prince 5(4) pair of SciPy's RK45 with ``rtol``/``atol``,
first trying one step over the whole interval; :meth:`flexjoint.plant.plant.Plant.advance`
runs it in the compiled kernel (same tableau, error norm and step control), and
here it is SciPy's own RK45. Both adaptive methods are what docs/scenario.md
(digital control) calls "an adaptive integrator between ticks".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import RK45, solve_ivp
from scipy.integrate._ivp import dop853_coefficients

from flexjoint.exceptions import SimulationError
from flexjoint.native.schema import bound

Derivative = Callable[[np.ndarray], np.ndarray]
INTEGRATORS: tuple[str, ...] = ("rk4", "rk8", "adaptive", "dopri5")
#: The integrators with an error control (``rtol``, ``atol``).
ADAPTIVE: tuple[str, ...] = ("adaptive", "dopri5")
#: Tolerances of the adaptive methods.
RTOL, ATOL = 1e-9, 1e-11
#: The compiled dopri5's step limit over one interval (one control period).
DOPRI5_MAX_STEPS = 100_000


def dopri5_limit_error(duration: float) -> SimulationError:
    """The error of a compiled dopri5 that hit :data:`DOPRI5_MAX_STEPS` over ``duration`` [s]."""
    return SimulationError(
        f"dopri5 took more than {DOPRI5_MAX_STEPS} steps over {duration:g} s; the plant is too "
        "stiff for it: use integrator='rk4' with a small max_step"
    )


def fixed_steps(duration: float, max_step: float) -> int:
    """How many equal steps of at most ``max_step`` [s] split ``duration`` [s] (at least 1)."""
    return max(1, math.ceil(duration / max_step - 1e-9))


#: The integrators the compiled kernel runs, and its code for each (``fj::Integrator``).
KERNEL_METHODS: dict[str, int] = {"rk4": 0, "dopri5": 1, "rk8": 2}
#: The Dormand-Prince 5(4) tableau (A, B, E) of SciPy's RK45, for the compiled ``"dopri5"``.
RK45_TABLEAU = (
    np.ascontiguousarray(RK45.A, dtype=float),
    np.asarray(RK45.B, dtype=float),
    np.asarray(RK45.E, dtype=float),
)


@dataclass(frozen=True, eq=False)
class KernelIntegrator:
    """How the compiled plant integrates one interval with the input held.

    Built by :meth:`of` from ``(method, duration, max_step)``; both
    :meth:`flexjoint.plant.plant.Plant.advance` and the whole-run native loop
    (``fj::IntegratorSettings`` in C++) read it, so the dispatch exists once.

    Attributes
    ----------
    method
        ``"rk4"``, ``"rk8"`` or ``"dopri5"``; ``code`` is the kernel's number for it.
    duration
        The interval T [s].
    steps, h
        Fixed steps of the interval and their length ``duration / steps`` [s] (rk4, rk8).
    A, B, E
        The tableau: rk8's (A (12, 12), B (12,), no E) or dopri5's (RK45's); rk4 has none.
    rtol, atol, max_steps
        dopri5's tolerances and step limit over the interval.
    """

    method: str
    code: int
    duration: float
    steps: int
    h: float
    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    rtol: float = RTOL
    atol: float = ATOL
    max_steps: int = DOPRI5_MAX_STEPS

    @classmethod
    def of(
        cls,
        method: str,
        duration: float,
        max_step: float,
        rtol: float = RTOL,
        atol: float = ATOL,
    ) -> KernelIntegrator:
        """The settings of ``method`` over ``duration`` [s] with steps of <= ``max_step`` [s].

        ``rtol``, ``atol``: dopri5's tolerances (the fixed-step methods keep them unused).
        """
        if method not in KERNEL_METHODS:
            raise SimulationError(
                f"the compiled plant integrates with {tuple(KERNEL_METHODS)}, not {method!r}"
            )
        steps = fixed_steps(duration, max_step)
        A, B, E = RK45_TABLEAU
        if method == "rk8":
            A, B, E = RK8_A, RK8_B, np.zeros(0)
        elif method == "rk4":
            A, B, E = np.zeros((0, 0)), np.zeros(0), np.zeros(0)
        code = KERNEL_METHODS[method]
        return cls(method, code, float(duration), steps, duration / steps, A, B, E, rtol, atol)

    def to_native(self, module: Any) -> Any:
        """The kernels' ``IntegratorSettings`` with these fields (by name)."""
        return bound(
            module.IntegratorSettings,
            method=self.code,
            duration=self.duration,
            h=self.h,
            steps=self.steps,
            A=self.A,
            B=self.B,
            E=self.E,
            rtol=self.rtol,
            atol=self.atol,
            max_steps=self.max_steps,
        )


def rk4_step(f: Derivative, x: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of ``x' = f(x)`` with step ``h`` [s]."""
    k1 = f(x)
    k2 = f(x + (0.5 * h) * k1)
    k3 = f(x + (0.5 * h) * k2)
    k4 = f(x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


#: The order-8 Runge-Kutta formula of DOP853 (Hairer, Norsett and Wanner, Solving Ordinary
#: Differential Equations I, 2nd ed., section II.10): stage matrix A (12, 12), strictly lower
#: triangular, and weights B (12,), as SciPy's DOP853 uses them (its 8th-order solution).
RK8_A: np.ndarray = np.ascontiguousarray(
    dop853_coefficients.A[: dop853_coefficients.N_STAGES, : dop853_coefficients.N_STAGES],
    dtype=float,
)
RK8_B: np.ndarray = np.ascontiguousarray(dop853_coefficients.B, dtype=float)


def rk8_step(f: Derivative, x: np.ndarray, h: float) -> np.ndarray:
    """One step of the order-8 formula of DOP853 (:data:`RK8_A`, :data:`RK8_B`), step ``h`` [s]."""
    K = np.empty((RK8_B.size, np.size(x)))
    for i in range(RK8_B.size):
        K[i] = f(x + h * (RK8_A[i, :i] @ K[:i]))
    return x + h * (RK8_B @ K)


def integrate_interval(
    f: Derivative,
    x: np.ndarray,
    duration: float,
    *,
    method: str = "rk4",
    max_step: float = 1e-4,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> np.ndarray:
    """State after ``duration`` [s] of ``x' = f(x)``.

    Parameters
    ----------
    method
        ``"rk4"``, ``"rk8"``, ``"adaptive"`` or ``"dopri5"``.
    max_step
        Largest RK4 or RK8 step [s].
    rtol, atol
        Tolerances of the adaptive integrator.

    Raises
    ------
    SimulationError
        ``duration`` negative or not finite, ``max_step`` not > 0, or an unknown method.
    """
    try:
        duration, max_step = float(duration), float(max_step)
    except (TypeError, ValueError):
        raise SimulationError(
            f"duration and max_step must be numbers [s], got {duration!r} and {max_step!r}"
        ) from None
    if not (0.0 <= duration < math.inf and 0.0 < max_step < math.inf):
        raise SimulationError(
            f"need a finite duration >= 0 and a finite max_step > 0 [s], got {duration!r} and "
            f"{max_step!r}"
        )
    if method in ("rk4", "rk8"):
        steps = fixed_steps(duration, max_step)
        h = duration / steps
        step = rk4_step if method == "rk4" else rk8_step
        for _ in range(steps):
            x = step(f, x, h)
        return x
    if method in ("adaptive", "dopri5"):
        sol = solve_ivp(
            lambda _t, y: f(y),
            (0.0, duration),
            x,
            method="DOP853" if method == "adaptive" else "RK45",
            rtol=rtol,
            atol=atol,
            max_step=duration,
            first_step=None if method == "adaptive" else duration,
        )
        if not sol.success:
            raise SimulationError(f"adaptive integrator failed: {sol.message}")
        return np.asarray(sol.y[:, -1])
    raise SimulationError(f"unknown integrator {method!r}; use one of {INTEGRATORS}")


__all__ = [
    "ADAPTIVE",
    "ATOL",
    "DOPRI5_MAX_STEPS",
    "INTEGRATORS",
    "RK8_A",
    "RK8_B",
    "RTOL",
    "dopri5_limit_error",
    "fixed_steps",
    "integrate_interval",
    "rk4_step",
    "rk8_step",
]
