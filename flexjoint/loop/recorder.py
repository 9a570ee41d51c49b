"""The run's record: the arrays both loops write, and the one place that builds the RunLog.

A :class:`Recorder` holds, for the ``N`` ticks of a run, the bounded row of each tick
(:data:`flexjoint.native.schema.ROW`), ``t``, ``q_des``, ``tau_sd``, ``lam_des``, the
controller's extras and the sensors' readings. The Python loop and the native loop
(:mod:`flexjoint.loop.ticks`) write into the same arrays and keep its ``done``
current; every exit of a run (completed, diverged, interrupted, failed) asks the
recorder for its log.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from flexjoint.controllers.base import Controller, ControlOutput
from flexjoint.exceptions import DivergenceError, FlexJointError, SimulationError
from flexjoint.loop.progress import Progress
from flexjoint.loop.runlog import RunLog
from flexjoint.model.saturation import saturation_summary
from flexjoint.native.schema import ROW, Dims
from flexjoint.plant.plant import Plant
from flexjoint.resources import check_memory
from flexjoint.sensors.stage import SensorStage


class Recorder:
    """The arrays of one run of ``N`` ticks and the logs of its exits.

    Parameters
    ----------
    plant, controller
        The run's plant (its torque limits give ``u_applied``) and controller (its
        ``desired_configurations`` fill the ticks whose output had no ``q_des``).
    N, period
        Ticks (rows) and control period [s].
    limits
        ``{signal: bound}`` of the row's fields.
    sensing
        The run's sensors (their readings are logged as ``meas_*``), or None.
    meta, bar
        The run's metadata and its progress bar.
    """

    def __init__(
        self,
        plant: Plant,
        controller: Controller,
        N: int,
        period: float,
        limits: Mapping[str, float],
        sensing: SensorStage | None,
        meta: dict[str, Any],
        bar: Progress,
    ) -> None:
        n, k = plant.n, plant.kappa
        self.plant, self.controller, self.N, self.period = plant, controller, N, period
        self.sensing, self.meta, self.bar, self.limits = sensing, meta, bar, dict(limits)
        #: where each signal sits in a row of :attr:`table`
        self.layout = ROW.layout(Dims(n, n, k))
        self.table = np.zeros((N, self.layout.width))
        self.limit_row = np.full(self.layout.width, np.inf)
        for name, lim in limits.items():
            self.limit_row[self.layout[name]] = lim
        self.t = np.arange(N) * period
        self.q_des, self.tau_sd = np.zeros((N, n)), np.zeros((N, n))
        self.lam_des = np.zeros((N, k))
        self.extras: dict[str, np.ndarray] = {}
        self.pending: list[int] = []  # ticks whose output had no q_des
        #: rows complete, and the time [s] of the tick being computed
        self.done, self.time = 0, 0.0

    def write(self, i: int, values: Mapping[str, np.ndarray], out: ControlOutput) -> bool:
        """Row ``i`` from the row's ``values`` by name and the controller's ``out``.

        False (and nothing but the row written) when the row breaks its bounds.
        """
        row = self.layout.pack(values, out=self.table[i])
        if not (np.abs(row) <= self.limit_row).all():  # also catches NaN
            return False
        if out.q_des is None:
            self.pending.append(i)
        else:
            self.q_des[i] = out.q_des
        self.tau_sd[i] = out.tau_sd
        self.lam_des[i] = out.lam_des
        for name, extra in out.extras.items():
            arr = self.extras.get(name)
            if arr is None:
                arr = self.extras[name] = np.zeros((self.N, *np.shape(extra)))
            arr[i] = extra
        self.done = i + 1
        return True

    def violation(self, i: int) -> tuple[str, str]:
        """The first signal of row ``i`` that is not finite or exceeds its bound, and why."""
        row = self.table[i]
        for name in self.layout.fields:
            value = row[self.layout[name]]
            if not np.all(np.isfinite(value)):
                return name, f"{name} is not finite ({value})"
            lim = self.limits.get(name)
            if lim is not None and float(np.max(np.abs(value), initial=0.0)) > lim:
                return (
                    name,
                    f"|{name}| = {float(np.max(np.abs(value))):.3g} exceeds its bound {lim:g}",
                )
        raise AssertionError("no violation in a row that failed its bounds")  # pragma: no cover

    # ------------------------------------------------------------------ exits
    def signals(self, rows: int, strict: bool) -> dict[str, np.ndarray]:
        """The logged signals of the first ``rows`` ticks.

        ``strict``: an error of ``desired_configurations`` is raised, else its ticks
        keep NaN for ``q_des`` (a partial log keeps its ticks).
        """
        todo = [i for i in self.pending if i < rows]
        if todo:  # in one batch, after the control loop
            try:
                Q = self.controller.desired_configurations(self.t[todo])
            except Exception:
                if strict:
                    raise
                Q = None
            self.q_des[todo] = np.nan if Q is None else Q
            self.pending = [i for i in self.pending if i >= rows]
        out = {"t": self.t[:rows], "q_des": self.q_des[:rows], "tau_sd": self.tau_sd[:rows]}
        out["lam_des"] = self.lam_des[:rows]
        u = self.table[:rows, self.layout["u"]]
        out["u_applied"] = self.plant.applied_torque(u)  # clip(u) by the torque limits
        out.update({name: self.table[:rows, s].copy() for name, s in self.layout.slices()})
        if self.sensing is not None:
            out.update(self.sensing.logged(rows))
        return out

    def log(self, rows: int, status: str, strict: bool = False, **info: Any) -> RunLog:
        """The log of the first ``rows`` ticks with ``status`` and ``info`` in its metadata."""
        self.bar.close()
        signals = self.signals(rows, strict)
        names = self.plant.robot.joint_names
        saturation = saturation_summary(signals["u"], signals["u_applied"], self.period, names)
        extras = {s: a[:rows] for s, a in self.extras.items()}
        return RunLog(signals, extras, {**self.meta, "saturation": saturation, "status": status})

    def diverged(self, row: int, t: float, signal: str, detail: str, raise_: bool) -> RunLog:
        """The log up to ``row``; raised in a :class:`DivergenceError` when ``raise_``."""
        log = self.log(row, "diverged")
        log.metadata.update(diverged_at=t, diverged_signal=signal, message=detail)
        if raise_:
            raise DivergenceError(
                f"simulation diverged at t = {t:.4f} s: {detail}", time=t, signal=signal, log=log
            )
        return log

    def stopped(self, rows: int, status: str, reason: str) -> RunLog:
        """The log of a run stopped at :attr:`time` (``"interrupted"`` or ``"failed"``)."""
        log = self.log(rows, status)
        log.metadata.update(stopped_at=self.time, message=reason)
        return log

    def failed(self, exc: Exception, where: str = "") -> Exception:
        """``exc`` (a flexjoint error) or a :class:`SimulationError` for it, with the log.

        ``log``, ``time`` [s] and ``reason`` are set on the returned error; a flexjoint
        error's message gains the time once. ``where``: the error came after the loop
        (all ``N`` rows are kept).
        """
        rows, t = (self.N if where else self.done), self.time
        reason = f"{where}{type(exc).__name__}: {exc}"
        log = self.stopped(rows, "failed", reason)
        if isinstance(exc, FlexJointError):
            error: Exception = exc
            note = "(simulation stopped at t = "
            if len(exc.args) == 1 and isinstance(exc.args[0], str) and note not in exc.args[0]:
                exc.args = (
                    f"{exc.args[0]} {note}{t:.4f} s; its log keeps the {rows} ticks computed)",
                )
        else:
            error = SimulationError(
                f"simulation stopped at t = {t:.4f} s by {reason}; the log (error.log) keeps the "
                f"{rows} ticks computed"
            )
        error.log, error.time, error.reason = log, t, reason  # type: ignore[attr-defined]
        return error

    def completed(self) -> RunLog:
        """The whole run's log (the ``q_des`` batch may raise: :meth:`failed` with ``where``)."""
        return self.log(self.N, "completed", strict=True)


def check_run_size(duration: float, period: float, n: int, k: int) -> int:
    """The ticks of a run of ``duration`` [s] at ``period`` [s], if its log fits in memory.

    The log holds, per tick, the bounded row (:data:`~flexjoint.native.schema.ROW`),
    ``t``, ``q_des``, ``tau_sd``, ``u_applied`` and ``lam_des`` (8 bytes each), more with
    extras.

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
    per_row = ROW.layout(Dims(n, n, k)).width + 3 * n + k + 1
    check_memory(
        8.0 * (ticks + 1) * per_row,
        f"the run log ({ticks + 1} ticks x {per_row} values x 8 B)",
        f"shorten the duration ({duration:g} s at {1 / period:g} Hz)",
        SimulationError,
    )
    return ticks


__all__ = ["Recorder", "check_run_size"]
