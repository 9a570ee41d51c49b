"""Checks of what a simulation is given: numbers, the start state, the controller's output.

:func:`checked_start` holds the start state to the constraint within a stated
tolerance (or projects it there); :func:`check_output_shapes` names a wrong-sized
signal in a controller's first output. Used by :func:`flexjoint.loop.simulation.simulate`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from flexjoint.controllers.base import ControlOutput
from flexjoint.exceptions import SimulationError
from flexjoint.plant.integrators import INTEGRATORS
from flexjoint.system.errors import OffConstraintError

if TYPE_CHECKING:
    from flexjoint.plant.plant import Plant

#: Default tolerance of the start check: ``|Psi(q0)|_inf`` (units of Phi, e.g. [m^2] for a
#: sphere, [m] for a plane) and ``|J_c q0'|_inf <= tol * max(1, |q0'|_inf)``.
START_TOLERANCE = 1e-6


def check_output_shapes(out: ControlOutput, n: int, k: int, name: str) -> None:
    """The shapes of a controller's first output, with a message naming the wrong one."""
    for what, value, shape in (
        ("tau_sd", out.tau_sd, (n,)),
        ("lam_des", out.lam_des, (k,)),
        ("q_des", out.q_des, (n,)),
    ):
        if value is not None and np.shape(value) != shape:
            hint = f" (e.g. ConstantTorque(u, kappa={k}))" if what == "lam_des" else ""
            raise SimulationError(
                f"{name}.step returned {what} of shape {np.shape(value)}; this plant (n = {n}, "
                f"kappa = {k}) needs shape {shape}{hint}"
            )


def number(value: Any, what: str, unit: str = "s") -> float:
    """``value`` as a float, or a :class:`SimulationError` naming it (and its ``unit``)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        raise SimulationError(f"{what} must be a number [{unit}], got {value!r}") from None


def tolerance(value: Any, name: str) -> float:
    """An adaptive integrator's tolerance ``name`` as a float, checked finite and > 0.

    Raises
    ------
    SimulationError
        It is not a number, not finite or not > 0.
    """
    tol = number(value, name, "relative" if name == "rtol" else "units of the state")
    if not (tol > 0 and math.isfinite(tol)):
        raise SimulationError(
            f"{name} must be finite and > 0, got {value!r} (e.g. {name}=1e-9; a tolerance "
            "of 0 would never accept a step)"
        )
    return tol


def check_settings(
    integrator: Any = "auto", max_step: Any = None, start_tolerance: Any = START_TOLERANCE
) -> tuple[float | None, float]:
    """``max_step`` [s] (or None: chosen) and ``start_tolerance`` as floats, after checking them.

    Raises
    ------
    SimulationError
        An unknown integrator (``"auto"`` or one of
        :data:`~flexjoint.plant.integrators.INTEGRATORS`); ``max_step`` not finite and > 0;
        ``start_tolerance`` not finite and >= 0.
    """
    tol = number(start_tolerance, "start_tolerance", "units of Phi")
    if not (tol >= 0 and math.isfinite(tol)):
        raise SimulationError(f"start_tolerance must be finite and >= 0, got {start_tolerance!r}")
    if not isinstance(integrator, str) or integrator not in ("auto", *INTEGRATORS):
        raise SimulationError(
            f"unknown integrator {integrator!r}; use 'auto' (the default, docs/integrators.md) "
            f"or one of {INTEGRATORS}"
        )
    if max_step is None:
        return None, tol
    step = number(max_step, "max_step")
    if not (step > 0 and math.isfinite(step)):
        raise SimulationError(f"max_step must be finite and > 0 [s], got {max_step!r}")
    return step, tol


def checked_start(
    plant: Plant, x: np.ndarray, tol: float, project: bool
) -> tuple[np.ndarray, dict[str, float] | None]:
    """The start state, checked (finite, on the constraint) or projected onto it."""
    n = plant.n
    if not np.all(np.isfinite(x)):
        bad = [int(i) for i in np.flatnonzero(~np.isfinite(x))]
        raise SimulationError(
            f"the start state must be finite; entries {bad} of (q, q', q_m, q_m') are {x[bad]}"
        )
    if plant.kappa == 0:
        return x, None
    system = plant.system
    q, v = x[:n], x[n : 2 * n]
    kin = system.kinematics(q)
    err = float(np.max(np.abs(kin.psi)))
    verr = float(np.max(np.abs(kin.J @ v)))
    vtol = tol * max(1.0, float(np.max(np.abs(v), initial=0.0)))
    if err <= tol and verr <= vtol:
        return x, None
    if not project:
        what = (
            f"q0 = {np.round(q, 6).tolist()} is off the constraint: |Psi| = {err:.3g} > "
            f"tolerance {tol:g}"
            if err > tol
            else f"q0' = {np.round(v, 6).tolist()} leaves the constraint: |J_c q0'| = "
            f"{verr:.3g} > tolerance {vtol:g}"
        )
        raise OffConstraintError(
            f"{what}; start on it (Plant.state(q), ConstrainedRobot.project(q)), pass "
            "project_start=True to project it, or a larger start_tolerance"
        )
    q = system.project(q)
    v = system.L(q) @ v[system.independent]
    x = x.copy()
    x[:n], x[n : 2 * n] = q, v
    return x, {"psi_before": err, "velocity_residual_before": verr}


__all__ = [
    "START_TOLERANCE",
    "check_output_shapes",
    "check_settings",
    "checked_start",
    "number",
    "tolerance",
]
