"""The closed loop: controller ticks, zero-order hold, integration, divergence, run log."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ._version import __version__
from .controllers.base import Controller, ControlOutput
from .exceptions import DivergenceError, SimulationError
from .integrators import INTEGRATORS, integrate_interval
from .plant import Plant
from .progress import Progress
from .runlog import RunLog

#: Default divergence bounds (max absolute value) per signal.
DEFAULT_BOUNDS: dict[str, float] = {"dq": 1e3, "dqm": 1e4, "tau_s": 1e5, "lam": 1e8}
BOUND_SIGNALS = ("q", "dq", "qm", "dqm", "tau_s", "lam", "u", "psi")

TickCallback = Callable[[float, np.ndarray, ControlOutput], None]


def simulate(
    plant: Plant,
    controller: Controller,
    x0: np.ndarray,
    duration: float,
    *,
    integrator: str = "rk4",
    max_step: float = 1e-4,
    bounds: Mapping[str, float] | None = None,
    progress: bool | None = None,
    metadata: Mapping[str, Any] | None = None,
    on_tick: TickCallback | None = None,
    raise_on_divergence: bool = True,
) -> RunLog:
    """Run ``controller`` on ``plant`` from ``x0`` for ``duration`` seconds.

    The controller runs every ``controller.period`` [s]; its torque is held
    while the plant is integrated (``integrator`` ``"rk4"`` with steps of at
    most ``max_step`` [s], or ``"adaptive"``). Every signal is logged at the
    control ticks.

    Parameters
    ----------
    bounds
        ``{signal: max |value|}`` that stop the run as diverged; merged over
        :data:`DEFAULT_BOUNDS`. Signals: q, dq, qm, dqm, tau_s, lam, u, psi.
    progress
        Show a progress bar (None: when stderr is a terminal).
    metadata
        Added to the log's metadata (scenario, settings ...).
    on_tick
        Called as ``on_tick(t, x, output)`` after each tick (e.g. a live viewer).
    raise_on_divergence
        If True a divergence raises :class:`DivergenceError` (its ``log`` holds
        the run so far); if False the truncated log is returned with
        ``metadata["status"] == "diverged"``.

    Returns
    -------
    RunLog
        Signals at the control rate.
    """
    x = plant.check_state(x0).copy()
    period = float(controller.period)
    if not (duration > 0 and math.isfinite(duration)):
        raise SimulationError(f"duration must be finite and > 0 [s], got {duration!r}")
    if not (period > 0 and math.isfinite(period)):
        raise SimulationError(f"controller period must be > 0 [s], got {period!r}")
    if integrator not in INTEGRATORS:
        raise SimulationError(f"unknown integrator {integrator!r}; use one of {INTEGRATORS}")
    if not (max_step > 0 and math.isfinite(max_step)):
        raise SimulationError(f"max_step must be finite and > 0 [s], got {max_step!r}")
    limits = dict(DEFAULT_BOUNDS)
    for name, bound in (bounds or {}).items():
        if name not in BOUND_SIGNALS:
            raise SimulationError(
                f"cannot bound unknown signal {name!r}; use one of {BOUND_SIGNALS}"
            )
        if not float(bound) > 0:
            raise SimulationError(f"bound of {name!r} must be > 0, got {bound!r}")
        limits[name] = float(bound)

    n, k = plant.n, plant.kappa
    N = int(round(duration / period)) + 1
    sig = {
        "t": np.zeros(N),
        **{s: np.zeros((N, n)) for s in ("q", "dq", "qm", "dqm", "q_des", "tau_s", "tau_sd", "u")},
        **{s: np.zeros((N, k)) for s in ("lam", "lam_des", "psi")},
    }
    extras: dict[str, np.ndarray] = {}
    bar = Progress(duration, enabled=progress)
    meta: dict[str, Any] = {
        "robot": plant.robot.source.to_dict() if plant.robot.source else {"kind": "unknown"},
        "robot_name": plant.robot.name,
        "joint_names": list(plant.robot.joint_names),
        "constraints": plant.system.describe(),
        "independent": plant.system.independent.tolist(),
        "controller": type(controller).__name__,
        "control_period": period,
        "integrator": integrator,
        "max_step": max_step,
        "duration": float(duration),
        "bounds": limits,
        "flexjoint_version": __version__,
    }
    meta.update(metadata or {})
    controller.reset()
    u = np.zeros(n)

    def diverge(row: int, t: float, signal: str, detail: str) -> RunLog:
        bar.close()
        rows = row
        log = RunLog(
            {s: a[:rows] for s, a in sig.items()},
            {s: a[:rows] for s, a in extras.items()},
            {
                **meta,
                "status": "diverged",
                "diverged_at": t,
                "diverged_signal": signal,
                "message": detail,
            },
        )
        if raise_on_divergence:
            raise DivergenceError(
                f"simulation diverged at t = {t:.4f} s: {detail}", time=t, signal=signal, log=log
            )
        return log

    for i in range(N):
        t = i * period
        meas = plant.measure(t, x, u, rotor=controller.uses_rotor_angles)
        out = controller.step(meas)
        u = np.asarray(out.u, dtype=float)
        s = plant.split(x)
        row = {
            "q": s.q,
            "dq": s.v,
            "qm": s.qm,
            "dqm": s.vm,
            "tau_s": meas.tau_s,
            "lam": meas.lam,
            "u": u,
            "psi": plant.system.kinematics(s.q).psi,
        }
        for name, value in row.items():
            if not np.all(np.isfinite(value)):
                return diverge(i, t, name, f"{name} is not finite ({value})")
            lim = limits.get(name)
            if lim is not None and float(np.max(np.abs(value), initial=0.0)) > lim:
                return diverge(
                    i,
                    t,
                    name,
                    f"|{name}| = {float(np.max(np.abs(value))):.3g} exceeds its bound {lim:g}",
                )
        sig["t"][i] = t
        for name, value in row.items():
            sig[name][i] = value
        q_des = out.q_des if out.q_des is not None else controller.desired_configuration(t)
        sig["q_des"][i] = np.nan if q_des is None else q_des
        sig["tau_sd"][i] = out.tau_sd
        sig["lam_des"][i] = out.lam_des
        for name, extra in out.extras.items():
            arr = extras.get(name)
            if arr is None:
                arr = extras[name] = np.zeros((N, *np.shape(extra)))
            arr[i] = extra
        if on_tick is not None:
            on_tick(t, x, out)
        bar.update(t)
        if i == N - 1:
            break
        held = u.copy()

        def rhs(y: np.ndarray, _u: np.ndarray = held) -> np.ndarray:
            return plant.derivative(y, _u)

        x = integrate_interval(
            rhs,
            x,
            period,
            method=integrator,
            max_step=max_step,
        )
        if not np.all(np.isfinite(x)):
            return diverge(i + 1, t + period, "state", "the plant state became non-finite")
    bar.close()
    return RunLog(sig, extras, {**meta, "status": "completed"})


__all__ = ["DEFAULT_BOUNDS", "simulate"]
