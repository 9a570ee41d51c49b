"""The sensors in the closed loop: truth in, a :class:`~flexjoint.plant.Measurement` out.

:func:`sensor_stage` picks the backend (the compiled pipeline when the plant runs
natively and ``flexjoint._native_sensors`` is built, else Python); the
:class:`SensorStage` turns the plant's true measurement of each tick into what
the controller receives and keeps every reading for the run log (``meas_*``).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from flexjoint.native.loader import resolve_backend, sensors_module
from flexjoint.plant.measurement import Measurement, RotorMeasurement
from flexjoint.resources import check_memory
from flexjoint.sensors.errors import SensorError
from flexjoint.sensors.lanes import Lanes, lanes
from flexjoint.sensors.pipeline import PythonPipeline
from flexjoint.sensors.settings import SIGNALS, Sensors

#: Run-log names of the readings: ``meas_<signal>`` for each signal of :data:`SIGNALS`.
LOGGED: tuple[str, ...] = tuple(f"meas_{s}" for s in SIGNALS)


class Pipeline(Protocol):
    """What both backends provide."""

    backend: str

    def reset(self) -> None:
        """Forget the run."""

    def step(self, tick: int, z: np.ndarray) -> np.ndarray:
        """Readings (L,) at ``tick`` from the truth ``z`` (L,)."""


class NativePipeline:
    """:class:`~flexjoint.sensors.pipeline.PythonPipeline` in ``flexjoint._native_sensors``."""

    backend = "native"

    def __init__(self, lanes: Lanes, module: Any) -> None:
        self.lanes = lanes
        self._kernel = module.Pipeline(lanes.seed, lanes.period, **lanes.arrays())
        self.step = self._kernel.step
        #: ``step_into(tick, x, tau_s, tau_s', lambda, lambda', out)``: z assembled in C++.
        self.step_into = self._kernel.step_into

    def reset(self) -> None:
        """Forget the run: the next step is tick 0."""
        self._kernel.reset()

    def set_state(self, state: Any) -> None:
        """Carry on from a pipeline's run state (the native loop's copy, handed to Python)."""
        self._kernel.set_state(state)


def pipeline(lanes: Lanes, backend: str = "auto") -> Pipeline:
    """The pipeline of ``lanes`` on ``backend`` (``"auto"``: native when built)."""
    module = sensors_module()
    reason = None if module is not None else "flexjoint._native_sensors is not built"
    if resolve_backend(backend, reason, "the sensor pipeline"):
        return NativePipeline(lanes, module)
    return PythonPipeline(lanes)


class SensorStage:
    """The sensors of one run: :meth:`apply` each tick, :meth:`logged` at the end.

    Parameters
    ----------
    sensors
        The settings.
    n, kappa
        Joints and constraints of the plant.
    period
        Control period T [s].
    ticks
        Rows of the run log (ticks + 1).
    backend
        ``"auto"``, ``"native"`` or ``"python"``.
    """

    def __init__(
        self, sensors: Sensors, n: int, kappa: int, period: float, ticks: int, backend: str
    ) -> None:
        self.sensors = sensors
        self.lanes = lanes(sensors, n, kappa, period)
        depth = int(self.lanes.delay.max(initial=0)) + 1
        check_memory(
            8.0 * (ticks + depth) * self.lanes.size,
            f"the sensors' readings and delay lines ({ticks} ticks + {depth - 1} ticks of "
            f"delay, x {self.lanes.size} lanes x 8 B)",
            "give a delay of fewer control ticks (Channel(delay=...)) or a shorter run",
            SensorError,
        )
        self.pipeline = pipeline(self.lanes, backend)
        self.table = np.zeros((ticks, self.lanes.size))
        o = self.lanes.offsets()
        self._slices = [slice(*o[s]) for s in SIGNALS]
        self._n = n
        self._into = getattr(self.pipeline, "step_into", None)

    @property
    def backend(self) -> str:
        """Which backend runs the pipeline."""
        return self.pipeline.backend

    def reset(self) -> None:
        """Forget the run."""
        self.pipeline.reset()

    def apply(self, tick: int, x: np.ndarray, truth: Measurement) -> Measurement:
        """What the controller receives at ``tick`` (same type as ``truth``).

        Its arrays are views of the log's row ``tick`` (written once, never changed).
        """
        y = self.table[tick]
        into = self._into
        if into is not None:  # the compiled pipeline reads the signals and writes the row
            into(tick, x, truth.tau_s, truth.dtau_s, truth.lam, truth.dlam, y)
        else:
            n = self._n
            z = np.concatenate(
                (x[: 2 * n], truth.tau_s, truth.dtau_s, truth.lam, truth.dlam, x[2 * n :])
            )
            y[:] = self.pipeline.step(tick, z)
        s = self._slices
        if isinstance(truth, RotorMeasurement):
            return RotorMeasurement(
                truth.t, y[s[0]], y[s[1]], y[s[2]], y[s[3]], y[s[4]], y[s[5]], y[s[6]], y[s[7]]
            )
        return Measurement(truth.t, y[s[0]], y[s[1]], y[s[2]], y[s[3]], y[s[4]], y[s[5]])

    def logged(self, rows: int) -> dict[str, np.ndarray]:
        """The readings of the first ``rows`` ticks as run-log arrays ``meas_<signal>``."""
        return {
            name: self.table[:rows, s].copy() for name, s in zip(LOGGED, self._slices, strict=True)
        }

    def metadata(self) -> dict[str, Any]:
        """The settings and the backend, for the run log."""
        return {**self.sensors.to_dict(), "backend": self.backend}


def sensor_stage(
    sensors: Sensors | None, n: int, kappa: int, period: float, ticks: int, backend: str
) -> SensorStage | None:
    """A :class:`SensorStage`, or None when ``sensors`` is None (the ideal path)."""
    if sensors is None:
        return None
    if not isinstance(sensors, Sensors):
        raise SensorError(f"sensors must be a flexjoint.sensors.Sensors (or None), got {sensors!r}")
    return SensorStage(sensors, n, kappa, period, ticks, backend)


__all__ = ["LOGGED", "NativePipeline", "Pipeline", "SensorStage", "pipeline", "sensor_stage"]
