"""The closed loop: controller ticks, zero-order hold, integration, divergence, run log."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ._version import __version__
from .controllers.base import Controller, ControlOutput
from .exceptions import DivergenceError, SimulationError
from .integrators import INTEGRATORS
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
    # The bounded signals of each tick share one row of `table` (one write, one check).
    columns = _columns(n, k)
    width = columns["psi"][1]
    table = np.zeros((N, width))
    limit_row = np.full(width, np.inf)
    for name, lim in limits.items():
        a, b = columns[name]
        limit_row[a:b] = lim
    sig = {
        "t": np.zeros(N),
        **{s: np.zeros((N, n)) for s in ("q_des", "tau_sd")},
        "lam_des": np.zeros((N, k)),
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
        "plant_backend": getattr(plant, "backend", "python"),
        "controller_backend": "native" if getattr(controller, "native", False) else "python",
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

    pending: list[int] = []  # ticks whose output had no q_des

    def signals(rows: int) -> dict[str, np.ndarray]:
        todo = [i for i in pending if i < rows]
        if todo:  # in one batch, after the control loop
            Q = controller.desired_configurations(sig["t"][todo])
            sig["q_des"][todo] = np.nan if Q is None else Q
        out = {name: arr[:rows] for name, arr in sig.items()}
        out.update({name: table[:rows, a:b].copy() for name, (a, b) in columns.items()})
        return out

    def diverge(row: int, t: float, signal: str, detail: str) -> RunLog:
        bar.close()
        log = RunLog(
            signals(row),
            {s: a[:row] for s, a in extras.items()},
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

    rotor = controller.uses_rotor_angles
    measure, step, advance = plant._measure_and_psi, controller.step, plant.advance
    tau_sd, lam_des, q_des = sig["tau_sd"], sig["lam_des"], sig["q_des"]
    sig["t"][:] = np.arange(N) * period
    for i in range(N):
        t = i * period
        meas, psi = measure(t, x, u, rotor)
        out = step(meas)
        u = np.asarray(out.u, dtype=float)
        if u.shape != (n,):
            raise SimulationError(
                f"{type(controller).__name__}.step returned u of shape {u.shape}; the plant has "
                f"{n} joints and needs shape ({n},)"
            )
        row = np.concatenate((x, meas.tau_s, meas.lam, u, psi), out=table[i])
        if not (np.abs(row) <= limit_row).all():  # also catches NaN
            name, detail = _violation(row, columns, limits)
            return diverge(i, t, name, detail)
        if out.q_des is None:
            pending.append(i)
        else:
            q_des[i] = out.q_des
        tau_sd[i] = out.tau_sd
        lam_des[i] = out.lam_des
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
        x = advance(x, u, period, method=integrator, max_step=max_step)
        if not np.isfinite(x).all():
            return diverge(i + 1, t + period, "state", "the plant state became non-finite")
    bar.close()
    return RunLog(signals(N), extras, {**meta, "status": "completed"})


def _columns(n: int, k: int) -> dict[str, tuple[int, int]]:
    """Column ranges of the bounded signals in a tick's row, in :data:`BOUND_SIGNALS` order."""
    sizes = {"q": n, "dq": n, "qm": n, "dqm": n, "tau_s": n, "lam": k, "u": n, "psi": k}
    out, start = {}, 0
    for name in BOUND_SIGNALS:
        out[name] = (start, start + sizes[name])
        start += sizes[name]
    return out


def _violation(
    row: np.ndarray, columns: Mapping[str, tuple[int, int]], limits: Mapping[str, float]
) -> tuple[str, str]:
    """The first signal of ``row`` that is not finite or exceeds its bound, and why."""
    for name, (a, b) in columns.items():
        value = row[a:b]
        if not np.all(np.isfinite(value)):
            return name, f"{name} is not finite ({value})"
        lim = limits.get(name)
        if lim is not None and float(np.max(np.abs(value), initial=0.0)) > lim:
            return name, f"|{name}| = {float(np.max(np.abs(value))):.3g} exceeds its bound {lim:g}"
    raise AssertionError("no violation in a row that failed its bounds")  # pragma: no cover


__all__ = ["DEFAULT_BOUNDS", "simulate"]
