"""The estimation stage's interface: readings in, the A1 signals and their rates out.

An :class:`Estimator` sits between the sensors and the two stages of a
:class:`~flexjoint.controllers.two_stage.TwoStageController`. Like the controller
it keeps no run state of its own: each tick is a function
``(readings, state) -> (estimate, next state)`` of an immutable
:class:`EstimatorState`, which the controller carries in its
:class:`~flexjoint.controllers.state.ControllerState`; after the controller has
computed its torque, :meth:`Estimator.sent` records it in the state (the
model-based filter propagates its model with the torques it sent).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.estimation.errors import EstimatorError
from flexjoint.estimation.settings import READ, Settings, sensor_delay
from flexjoint.plant.measurement import Measurement
from flexjoint.sensors import Sensors


def _read_only(value: np.ndarray) -> np.ndarray:
    arr = np.array(value, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, slots=True)
class EstimatorState:
    """What an estimator carries from one tick to the next.

    Attributes
    ----------
    tick
        Ticks seen so far (the next reading is that tick's), >= 0.
    x
        The estimator's own vector (its estimate, or its history of readings), 1-D.
    sent
        The torques (D + 1, n) [N m] the controller sent at the last D + 1 ticks,
        oldest first (zeros before the first tick).
    """

    tick: int
    x: np.ndarray
    sent: np.ndarray

    def __post_init__(self) -> None:
        if isinstance(self.tick, bool) or not isinstance(self.tick, int) or self.tick < 0:
            raise EstimatorError(
                f"estimator state tick must be a whole number >= 0, got {self.tick!r}"
            )
        object.__setattr__(self, "x", _read_only(self.x))
        object.__setattr__(self, "sent", _read_only(self.sent))
        if self.x.ndim != 1 or self.sent.ndim != 2:
            raise EstimatorError(
                f"estimator state needs x 1-D and sent 2-D, got {self.x.shape}, {self.sent.shape}"
            )


class Estimator(ABC):
    """The estimation stage of one controller (built by :func:`flexjoint.estimation.bind`).

    Parameters
    ----------
    settings
        A :class:`~flexjoint.estimation.settings.KalmanFilter` or
        :class:`~flexjoint.estimation.settings.SavitzkyGolay`.
    n, n_f, kappa
        Joints, flexible joints and constraint rows of the controller's model.
    period
        Control period T [s].
    """

    def __init__(self, settings: Settings, n: int, n_f: int, kappa: int, period: float) -> None:
        self.settings = settings
        self.n, self.n_f, self.kappa = int(n), int(n_f), int(kappa)
        self.period = float(period)
        #: D, the delay [ticks] it predicts over.
        self.delay = settings.delay

    @property
    def native(self) -> bool:
        """True when a compiled estimator runs each tick (this base: False, Python)."""
        return False

    @property
    def name(self) -> str:
        """``"kalman"`` or ``"savgol"``."""
        return self.settings.kind

    @abstractmethod
    def initial(self) -> EstimatorState:
        """The state before the first tick."""

    @abstractmethod
    def estimate(self, m: Measurement, state: EstimatorState) -> tuple[Measurement, EstimatorState]:
        """The estimated A1 signals at ``m.t`` from the readings ``m``, and the next state."""

    def check_readings(self, m: Measurement) -> None:
        """Refuse readings whose sizes are not this estimator's model's.

        Raises
        ------
        EstimatorError
            A signal of ``m`` (``q``, ``dq``: n; ``tau_s``, ``dtau_s``: n_f; ``lam``:
            kappa) has another shape, naming it and both sizes.
        """
        sizes = {"q": self.n, "dq": self.n, "tau_s": self.n_f, "dtau_s": self.n_f}
        sizes["lam"] = self.kappa
        for name, size in sizes.items():
            shape = np.shape(getattr(m, name))
            if shape != (size,):
                raise EstimatorError(
                    f"the reading {name} has shape {shape}, but the {self.name} estimator's "
                    f"model has {size} entries there ({self.n} joints, {self.n_f} flexible, "
                    f"{self.kappa} constraint rows): give it the readings of its own arm"
                )

    def sent(self, state: EstimatorState, u: np.ndarray) -> EstimatorState:
        """``state`` with the torque ``u`` (n,) [N m] sent at its tick appended to ``sent``."""
        sent = np.empty_like(state.sent)
        sent[:-1], sent[-1] = state.sent[1:], u
        return EstimatorState(state.tick, state.x, sent)

    def check_sensors(self, sensors: Sensors | None) -> None:
        """Refuse a run whose sensors this estimator was not told about.

        Raises
        ------
        EstimatorError
            ``sensors`` (None: exact signals, no delay) delay the read signals by
            another number of ticks than :attr:`delay`.
        """
        if sensors is not None and not isinstance(sensors, Sensors):
            return  # not sensors at all: the sensor stage says so
        actual = 0 if sensors is None else sensor_delay(sensors)
        if actual != self.delay:
            where = (
                "the run has exact signals (sensors=None)"
                if sensors is None
                else (f"the run's sensors delay {', '.join(READ)} by {actual} ticks")
            )
            raise EstimatorError(
                f"the {self.name} estimator was told a delay of {self.delay} ticks (its "
                f"settings' sensors), but {where}: build it with the run's sensors"
            )

    def metadata(self) -> dict[str, Any]:
        """The settings, for the run log (``metadata["estimator"]``)."""
        return self.settings.to_dict()


__all__ = ["Estimator", "EstimatorState"]
