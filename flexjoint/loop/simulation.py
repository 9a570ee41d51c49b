"""The closed loop: controller ticks, zero-order hold, integration, divergence, run log."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from flexjoint._version import __version__
from flexjoint.controllers.base import Controller, ControlOutput
from flexjoint.exceptions import (
    DivergenceError,
    FlexJointError,
    SimulationError,
    SimulationInterrupted,
)
from flexjoint.loop.checks import (
    START_TOLERANCE,
    check_output_shapes,
    check_settings,
    checked_start,
    number,
)
from flexjoint.loop.native_loop import NativeLoop, choose
from flexjoint.loop.progress import Progress
from flexjoint.loop.runlog import RunLog
from flexjoint.model.assumptions import drives_record, inertia_record
from flexjoint.model.saturation import check_start_limits, losses_metadata, saturation_summary
from flexjoint.model.sources import added_frames
from flexjoint.plant.integrators import DOPRI5_MAX_STEPS
from flexjoint.plant.plant import Plant
from flexjoint.resources import check_memory
from flexjoint.sensors import Sensors, sensor_stage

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
    start_tolerance: float = START_TOLERANCE,
    project_start: bool = False,
    sensors: Sensors | None = None,
    loop: str = "auto",
) -> RunLog:
    """Run ``controller`` on ``plant`` from ``x0`` for ``duration`` seconds.

    The controller runs every ``controller.period`` [s]; its torque is held
    while the plant is integrated (``integrator`` ``"rk4"`` or ``"rk8"`` with steps
    of at most ``max_step`` [s], ``"adaptive"`` or ``"dopri5"``). Every signal is logged at the
    control ticks.

    The run covers a whole number of control periods: ``duration`` is rounded to
    the nearest one (``metadata["duration"]`` is then the time that ran and
    ``metadata["duration_requested"]`` the one asked for); a duration shorter than
    one period is refused.

    A run that stops early keeps what it computed: divergence as described under
    ``raise_on_divergence``; any error raised by the controller, a constraint,
    the plant or ``on_tick`` is re-raised with the partial log (status
    ``"failed"``) in its ``log`` attribute, the time in ``time`` and the reason in
    ``reason`` (a flexjoint error keeps its type, any other error becomes a
    :class:`~flexjoint.exceptions.SimulationError` chained to it); Ctrl-C raises
    :class:`~flexjoint.exceptions.SimulationInterrupted` (a ``KeyboardInterrupt``)
    with the partial log (status ``"interrupted"``).

    Parameters
    ----------
    x0
        Start state (4 n,) ``(q, q', q_m, q_m')``, finite, with ``q`` on the
        constraint and ``q'`` tangent to it within ``start_tolerance``.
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
    start_tolerance
        Largest ``|Psi(q0)|_inf`` accepted (units of Phi) and, relative to
        ``max(1, |q0'|_inf)``, largest ``|J_c q0'|_inf`` [default 1e-6].
    project_start
        If True a start off the constraint is projected onto it instead of refused:
        ``q0`` by :meth:`~flexjoint.system.constrained_robot.ConstrainedRobot.project` (same
        independent joints), ``q0' = L(q0) q0'^1``; rotor states are kept. The log's
        ``metadata["start_projected"]`` records the residuals before.
    sensors
        What the controller's sensors read (:class:`~flexjoint.sensors.Sensors`,
        docs/sensors.md); None: the exact A1 signals. The log keeps the truth in its
        usual arrays and the readings in ``meas_q``, ``meas_dq``, ... (N, .); the
        settings are in ``metadata["sensors"]``.
    loop
        ``"auto"`` (every tick in compiled code where :mod:`flexjoint.loop.native_loop`
        applies, else in Python), ``"native"`` (that or
        :class:`~flexjoint.native.errors.NativeUnavailableError` saying why) or
        ``"python"``. ``metadata["loop"]`` records which ran (and
        ``metadata["loop_reason"]`` why not the native one).

    Returns
    -------
    RunLog
        Signals at the control rate.

    Raises
    ------
    SimulationError
        Bad settings or start state (shape, non-finite values).
    OffConstraintError
        ``x0`` is off the constraint beyond ``start_tolerance`` (and
        ``project_start`` is False); the message gives ``|Psi|`` and the tolerance.
    """
    if not isinstance(plant, Plant):
        raise SimulationError(f"plant must be a flexjoint Plant, got {plant!r}")
    if not callable(getattr(controller, "step", None)) or not hasattr(controller, "period"):
        raise SimulationError(
            f"controller must be a flexjoint Controller (step(measurement), period), got "
            f"{controller!r}"
        )
    try:
        x = plant.check_state(x0).copy()
    except (TypeError, ValueError):
        raise SimulationError(
            f"the start state must be {plant.size} numbers {plant.layout.describe()}, got {x0!r}"
        ) from None
    period = number(controller.period, "controller period")
    duration = number(duration, "duration")
    if not (duration > 0 and math.isfinite(duration)):
        raise SimulationError(f"duration must be finite and > 0 [s], got {duration!r}")
    if not (period > 0 and math.isfinite(period)):
        raise SimulationError(f"controller period must be > 0 [s], got {period!r}")
    if duration < period * (1.0 - 1e-9):
        raise SimulationError(
            f"duration {duration:g} s is shorter than one control period ({period:g} s) of "
            f"{type(controller).__name__}; simulate at least {period:g} s"
        )
    max_step, start_tolerance = check_settings(integrator, max_step, start_tolerance)
    if period / max_step > DOPRI5_MAX_STEPS:  # a run that would never end
        raise SimulationError(
            f"max_step {max_step:g} s makes {period / max_step:.3g} steps per control period "
            f"({period:g} s), more than {DOPRI5_MAX_STEPS}; use max_step >= "
            f"{period / DOPRI5_MAX_STEPS:g} s"
        )
    if bounds is not None and not isinstance(bounds, Mapping):
        raise SimulationError(f"bounds must be a {{signal: max |value|}} mapping, got {bounds!r}")
    if metadata is not None and not isinstance(metadata, Mapping):
        raise SimulationError(f"metadata must be a mapping (e.g. a dict), got {metadata!r}")
    if on_tick is not None and not callable(on_tick):
        raise SimulationError(f"on_tick must be callable as on_tick(t, x, output), got {on_tick!r}")
    limits = dict(DEFAULT_BOUNDS)
    for name, bound in (bounds or {}).items():
        if name not in BOUND_SIGNALS:
            raise SimulationError(
                f"cannot bound unknown signal {name!r}; use one of {BOUND_SIGNALS}"
            )
        value = number(bound, f"bound of {name!r}", "units of the signal")
        if not value > 0:
            raise SimulationError(f"bound of {name!r} must be > 0, got {bound!r}")
        limits[name] = value

    estimation = getattr(controller, "check_sensors", lambda s: None)(sensors)  # its delay
    python_reason = choose(plant, controller, loop, on_tick, integrator, sensors)
    n, k = plant.n, plant.kappa
    x, projected = checked_start(plant, x, start_tolerance, project_start)
    check_start_limits(plant.robot, x[:n])  # a torque limit below the gravity torque at x0
    ticks = check_run_size(duration, period, n, k)
    N = ticks + 1
    ran = ticks * period
    backend = "auto" if getattr(plant, "backend", "python") == "native" else "python"
    # The bounded signals of each tick share one row of `table` (one write, one check).
    columns = _columns(n, k)
    width = columns["psi"][1]
    sensing = sensor_stage(sensors, n, k, period, N, backend)
    table = np.zeros((N, width))
    limit_row = np.full(width, np.inf)
    for name, lim in limits.items():
        a, b = columns[name]
        limit_row[a:b] = lim
    sig = {
        "t": np.zeros(N),
        **{s: np.zeros((N, n)) for s in ("q_des", "tau_sd")},
        "lam_des": np.zeros((N, k)),
        "u_applied": np.zeros((N, n)),  # clip(u) by the torque limits (saturation.py)
    }
    extras: dict[str, np.ndarray] = {}
    bar = Progress(duration, enabled=progress)
    meta: dict[str, Any] = {
        "robot": plant.robot.source.to_dict() if plant.robot.source else {"kind": "unknown"},
        "added_frames": added_frames(plant.robot.model, plant.robot.source),
        "drives": drives_record(plant.robot),
        "inertia_repairs": inertia_record(plant.robot),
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
        "loop": "python" if python_reason else "native",
        **({"loop_reason": python_reason} if python_reason else {}),
        **({"estimator": estimation} if estimation else {}),
        "flexjoint_version": __version__,
        **losses_metadata(plant.robot),  # friction and torque limits (docs/friction.md)
    }
    if abs(ran - duration) > 1e-9 * period:
        meta["duration"], meta["duration_requested"] = ran, float(duration)
    if projected:
        meta["start_projected"] = projected
    if sensing is not None:
        meta["sensors"] = sensing.metadata()
    meta.update(metadata or {})
    controller.reset()
    if sensing is not None:
        sensing.reset()
    u = np.zeros(n)

    pending: list[int] = []  # ticks whose output had no q_des

    def signals(rows: int) -> dict[str, np.ndarray]:
        todo = [i for i in pending if i < rows]
        if todo:  # in one batch, after the control loop
            try:
                Q = controller.desired_configurations(sig["t"][todo])
            except Exception:
                if rows == N and not stopped:
                    raise
                Q = None  # a partial log keeps its ticks even if q_des cannot be had
            sig["q_des"][todo] = np.nan if Q is None else Q
        out = {name: arr[:rows] for name, arr in sig.items()}
        out.update({name: table[:rows, a:b].copy() for name, (a, b) in columns.items()})
        if sensing is not None:
            out.update(sensing.logged(rows))
        return out

    def diverge(row: int, t: float, signal: str, detail: str) -> RunLog:
        bar.close()
        sig_rows = signals(row)
        log = RunLog(
            sig_rows,
            {s: a[:row] for s, a in extras.items()},
            {
                **meta,
                "saturation": _saturation(sig_rows, period, names),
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

    def stopped_log(rows: int, t: float, status: str, reason: str) -> RunLog:
        bar.close()
        rows_signals = signals(rows)
        return RunLog(
            rows_signals,
            {s: a[:rows] for s, a in extras.items()},
            {
                **meta,
                "saturation": _saturation(rows_signals, period, names),
                "status": status,
                "stopped_at": t,
                "message": reason,
            },
        )

    rotor = controller.uses_rotor_angles
    layout, mixed = plant.layout, plant.layout.mixed
    measure, step, advance = plant._measure_and_psi, controller.step, plant.advance
    tau_sd, lam_des, q_des = sig["tau_sd"], sig["lam_des"], sig["q_des"]
    u_applied, applied = sig["u_applied"], plant.applied_torque
    names = plant.robot.joint_names
    sig["t"][:] = np.arange(N) * period
    done, t = 0, 0.0  # rows complete; time of the tick being computed [s]
    stopped, failure, where = False, None, ""  # failure: the error that stopped the run
    fast = (
        None
        if python_reason
        else NativeLoop(plant, controller, integrator, max_step, limit_row, N, sensing)
    )
    try:
        if fast is not None:  # the native loop (flexjoint.loop.native_loop) runs the ticks it can
            status = fast.run(
                x, u, table, tau_sd, lam_des, q_des, bar.update if bar.enabled else None
            )
            done, t = fast.rows(pending, extras), fast.time
            u_applied[:done] = applied(table[:done, slice(*columns["u"])])
            if status == fast.DIVERGED:
                return diverge(done, done * period, *_violation(table[done], columns, limits))
            if status == fast.NONFINITE:
                return diverge(done, t + period, "state", "the plant state became non-finite")
            fast.check(meta)  # raises the dopri5 error; records a hand-over to Python
        for i in range(done, N):
            t = i * period
            meas, psi = measure(t, x, u, rotor)
            out = step(meas if sensing is None else sensing.apply(i, x, meas))
            u = np.asarray(out.u, dtype=float)
            if u.shape != (n,):
                raise SimulationError(
                    f"{type(controller).__name__}.step returned u of shape {u.shape}; the plant "
                    f"has {n} joints and needs shape ({n},)"
                )
            if i == 0:
                check_output_shapes(out, n, k, type(controller).__name__)
            if mixed:  # the log keeps the (4 n,) layout (docs/rigid_joints.md)
                xs, ts = layout.full_state(x), plant.joint_torque(x, u)  # clipped, less friction
            else:
                xs, ts = x, meas.tau_s
            row = np.concatenate((xs, ts, meas.lam, u, psi), out=table[i])
            if not (np.abs(row) <= limit_row).all():  # also catches NaN
                name, detail = _violation(row, columns, limits)
                return diverge(i, t, name, detail)
            if out.q_des is None:
                pending.append(i)
            else:
                q_des[i] = out.q_des
            tau_sd[i] = out.tau_sd
            u_applied[i] = applied(u)
            lam_des[i] = out.lam_des
            for name, extra in out.extras.items():
                arr = extras.get(name)
                if arr is None:
                    arr = extras[name] = np.zeros((N, *np.shape(extra)))
                arr[i] = extra
            done = i + 1
            if on_tick is not None:
                on_tick(t, x, out)
            bar.update(t)
            if i == N - 1:
                break
            x = advance(x, u, period, method=integrator, max_step=max_step)
            if not np.isfinite(x).all():
                return diverge(i + 1, t + period, "state", "the plant state became non-finite")
    except DivergenceError:
        raise
    except KeyboardInterrupt:
        stopped = True
        if fast is not None and done < fast.done:  # stopped inside the native loop
            done, t = fast.rows(pending, extras), fast.time
            u_applied[:done] = applied(table[:done, slice(*columns["u"])])
        raise SimulationInterrupted(
            f"simulation interrupted at t = {t:.4f} s; the log keeps the {done} ticks computed",
            time=t,
            log=stopped_log(done, t, "interrupted", "interrupted (KeyboardInterrupt)"),
        ) from None
    except Exception as exc:
        failure = exc
        if fast is not None and done < fast.done:
            done, t = fast.rows(pending, extras), fast.time
            u_applied[:done] = applied(table[:done, slice(*columns["u"])])
    if failure is None:
        bar.close()
        try:
            final = signals(N)
        except Exception as exc:  # the batch of q_des after the loop
            failure, where = exc, f"{type(controller).__name__}.desired_configurations: "
    if failure is not None:
        stopped = True
        rows = N if where else done
        reason = f"{where}{type(failure).__name__}: {failure}"
        error = _with_log(failure, stopped_log(rows, t, "failed", reason), t, rows)
        if error is failure:
            raise failure
        raise error from failure
    return RunLog(
        final,
        extras,
        {**meta, "saturation": _saturation(final, period, names), "status": "completed"},
    )


def _saturation(
    signals: Mapping[str, np.ndarray], period: float, names: tuple[str, ...]
) -> dict[str, Any]:
    """Per joint ticks and seconds of saturation (``u_applied != u``) of the logged rows."""
    return saturation_summary(signals["u"], signals["u_applied"], period, names)


def _with_log(exc: Exception, log: RunLog, t: float, done: int) -> Exception:
    """``exc`` (a flexjoint error) or a :class:`SimulationError` for it, carrying ``log``.

    ``log``, ``time`` [s] and ``reason`` are set on the returned error; a flexjoint
    error's message gains the time once.
    """
    reason = str(log.metadata["message"])
    if isinstance(exc, FlexJointError):
        error: Exception = exc
        note = "(simulation stopped at t = "
        if len(exc.args) == 1 and isinstance(exc.args[0], str) and note not in exc.args[0]:
            exc.args = (f"{exc.args[0]} {note}{t:.4f} s; its log keeps the {done} ticks computed)",)
    else:
        error = SimulationError(
            f"simulation stopped at t = {t:.4f} s by {reason}; the log (error.log) keeps the "
            f"{done} ticks computed"
        )
    error.log, error.time, error.reason = log, t, reason  # type: ignore[attr-defined]
    return error


def check_run_size(duration: float, period: float, n: int, k: int) -> int:
    """The ticks of a run of ``duration`` [s] at ``period`` [s], if its log fits in memory.

    The log holds, per tick, the bounded signals (``6 n + 2 k``), ``t``, ``q_des``,
    ``tau_sd``, ``u_applied`` and ``lam_des`` (8 bytes each), more with extras.

    Raises
    ------
    SimulationError
        Too many ticks to count, or a log above :func:`flexjoint.resources.memory_limit`
        (the message gives its size and the limit).
    """
    if not duration / period < 2.0**53:  # 1e308 s: no whole number of ticks
        raise SimulationError(
            f"duration {duration:g} s is {duration / period:.3g} control periods of {period:g} s, "
            "too many to count; shorten the duration"
        )
    ticks = max(1, int(round(duration / period)))
    per_row = 9 * n + 3 * k + 1
    check_memory(
        8.0 * (ticks + 1) * per_row,
        f"the run log ({ticks + 1} ticks x {per_row} values x 8 B)",
        f"shorten the duration ({duration:g} s at {1 / period:g} Hz)",
        SimulationError,
    )
    return ticks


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


__all__ = ["DEFAULT_BOUNDS", "START_TOLERANCE", "check_run_size", "simulate"]
