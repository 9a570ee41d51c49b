"""The closed loop: controller ticks, zero-order hold, integration, divergence, run log.

:func:`simulate` checks its inputs, picks the loop (:mod:`flexjoint.loop.native_loop`
or :class:`~flexjoint.loop.ticks.PythonLoop`, one protocol), runs it into a
:class:`~flexjoint.loop.recorder.Recorder` and asks the recorder for the log of the
exit the run took. Its settings are one :class:`~flexjoint.loop.options.SimulationOptions`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint.controllers.base import Controller
from flexjoint.exceptions import DivergenceError, SimulationError, SimulationInterrupted
from flexjoint.loop.checks import START_TOLERANCE, checked_start
from flexjoint.loop.metadata import run_metadata
from flexjoint.loop.native_loop import NativeLoop, choose
from flexjoint.loop.options import DEFAULT_BOUNDS, SimulationOptions, run_timing
from flexjoint.loop.progress import Progress
from flexjoint.loop.recorder import Recorder, check_run_size
from flexjoint.loop.runlog import RunLog
from flexjoint.loop.ticks import LoopState, PythonLoop, TickLoop
from flexjoint.model.saturation import check_start_limits
from flexjoint.plant.plant import Plant
from flexjoint.sensors import sensor_stage


def simulate(
    plant: Plant,
    controller: Controller,
    x0: np.ndarray,
    duration: float,
    options: SimulationOptions | None = None,
    **settings: Any,
) -> RunLog:
    """Run ``controller`` on ``plant`` from ``x0`` for ``duration`` seconds.

    The controller runs every ``controller.period`` [s]; its torque is held while the
    plant is integrated. Every signal is logged at the control ticks. The run covers a
    whole number of control periods: ``duration`` is rounded to the nearest one
    (``metadata["duration"]`` is then the time that ran, ``metadata["duration_requested"]``
    the one asked for); a duration shorter than one period is refused.

    A run that stops early keeps what it computed: a divergence as
    ``raise_on_divergence`` says; any error raised by the controller, a constraint, the
    plant or ``on_tick`` is re-raised with the partial log (status ``"failed"``) in its
    ``log`` attribute, the time in ``time`` and the reason in ``reason`` (a flexjoint error
    keeps its type, any other becomes a :class:`~flexjoint.exceptions.SimulationError`
    chained to it); Ctrl-C raises :class:`~flexjoint.exceptions.SimulationInterrupted` with
    the partial log (status ``"interrupted"``).

    Parameters
    ----------
    x0
        Start state (2 n + 2 n_f,) ``(q, q', q_m, q_m')``, finite, with ``q`` on the
        constraint and ``q'`` tangent to it within ``start_tolerance``.
    options, **settings
        A :class:`~flexjoint.loop.options.SimulationOptions` and/or its fields by keyword
        (``integrator``, ``max_step``, ``bounds``, ``progress``, ``metadata``, ``on_tick``,
        ``raise_on_divergence``, ``start_tolerance``, ``project_start``, ``sensors``,
        ``loop``); a keyword wins over ``options``. ``metadata["loop"]`` records which
        loop ran (and ``metadata["loop_reason"]`` why not the native one).

    Returns
    -------
    RunLog
        Signals at the control rate.

    Raises
    ------
    SimulationError
        Bad settings or start state (shape, non-finite values).
    OffConstraintError
        ``x0`` is off the constraint beyond ``start_tolerance`` (and ``project_start`` is
        False); the message gives ``|Psi|`` and the tolerance.
    """
    x = _checked_start_state(plant, controller, x0)
    period, duration = run_timing(controller, duration)
    opts = SimulationOptions.of(options, settings)
    opts.check_timing(period)  # a max_step given: before any work
    opts = opts.resolved(plant, x, period)
    opts.check_timing(period)
    estimation = getattr(controller, "check_sensors", lambda s: None)(opts.sensors)  # its delay
    python_reason = choose(plant, controller, opts)
    n, k = plant.n, plant.kappa
    x, projected = checked_start(plant, x, opts.start_tolerance, opts.project_start)
    check_start_limits(plant.robot, x[:n])  # a torque limit below the gravity torque at x0
    N = check_run_size(duration, period, n, k) + 1
    sensing = sensor_stage(opts.sensors, n, k, period, N, "auto" if plant.kernel else "python")
    timing = (period, duration, (N - 1) * period)
    meta = run_metadata(plant, controller, opts, timing, python_reason, estimation)
    if projected:
        meta["start_projected"] = projected
    if sensing is not None:
        meta["sensors"] = sensing.metadata()
    meta.update(opts.metadata or {})
    controller.reset()
    if sensing is not None:
        sensing.reset()
    bar = Progress(duration, enabled=opts.progress)
    record = Recorder(plant, controller, N, period, opts.limits, sensing, meta, bar)
    loops: list[TickLoop] = [PythonLoop(plant, controller, opts, sensing)]
    if python_reason is None:  # the native loop runs the ticks it can, Python the rest
        loops.insert(0, NativeLoop(plant, controller, opts, record, sensing))
    return _run(loops, LoopState(x, np.zeros(n)), record, opts)


def _checked_start_state(plant: Any, controller: Any, x0: Any) -> np.ndarray:
    """A copy of ``x0`` as the plant's state, after checking the plant and controller."""
    if not isinstance(plant, Plant):
        raise SimulationError(f"plant must be a flexjoint Plant, got {plant!r}")
    if not callable(getattr(controller, "step", None)) or not hasattr(controller, "period"):
        raise SimulationError(
            f"controller must be a flexjoint Controller (step(measurement), period), got "
            f"{controller!r}"
        )
    try:
        return plant.check_state(x0).copy()
    except (TypeError, ValueError):
        raise SimulationError(
            f"the start state must be {plant.size} numbers {plant.layout.describe()}, got {x0!r}"
        ) from None


def _run(
    loops: list[TickLoop], state: LoopState, record: Recorder, opts: SimulationOptions
) -> RunLog:
    """Run ``loops`` in turn (each goes on where the last handed over); the exit's log."""
    try:
        for loop in loops:
            outcome = loop.run(state, record)
            if outcome.kind != "handover":
                break
    except DivergenceError:
        raise
    except KeyboardInterrupt:
        t, done = record.time, record.done
        raise SimulationInterrupted(
            f"simulation interrupted at t = {t:.4f} s; the log keeps the {done} ticks computed",
            time=t,
            log=record.stopped(done, "interrupted", "interrupted (KeyboardInterrupt)"),
        ) from None
    except Exception as exc:
        error = record.failed(exc)
        if error is exc:
            raise
        raise error from exc
    if outcome.kind == "diverged":
        raise_ = opts.raise_on_divergence
        return record.diverged(outcome.row, outcome.time, outcome.signal, outcome.detail, raise_)
    try:
        return record.completed()
    except Exception as exc:  # the batch of q_des after the loop
        error = record.failed(exc, f"{type(record.controller).__name__}.desired_configurations: ")
        if error is exc:
            raise
        raise error from exc


__all__ = ["DEFAULT_BOUNDS", "START_TOLERANCE", "SimulationOptions", "check_run_size", "simulate"]
