"""What a user chooses: the estimators' settings, frozen and validated when made.

* :class:`KalmanFilter` -- the model-based filter (:mod:`.kalman`);
* :class:`SavitzkyGolay` -- the model-free differentiator (:mod:`.savgol`);
* ``"none"`` (or None) -- no estimator: the controller reads the sensors as today.

Both estimators are told the sensors they read (a :class:`~flexjoint.sensors.Sensors`):
the Kalman filter takes its measurement covariances from them, and both take
the delay they compensate from them. :func:`settings_for` builds either by name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from flexjoint.estimation.errors import EstimatorError
from flexjoint.sensors import Sensors

#: Names of :func:`settings_for` (and of ``two_stage(..., estimator=...)``).
ESTIMATORS: tuple[str, ...] = ("none", "kalman", "savgol")
#: The signals an estimator reads (their rates it forms itself).
READ: tuple[str, ...] = ("q", "tau_s", "lam")


def _positive(value: Any, name: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise EstimatorError(f"{name} must be a number > 0 [{unit}], got {value!r}")
    v = float(value)
    if not (v > 0 and math.isfinite(v)):
        raise EstimatorError(
            f"{name} must be finite and > 0 [{unit}] (a covariance must be positive), got {value!r}"
        )
    return v


def _optional(value: Any, name: str, unit: str) -> float | None:
    return None if value is None else _positive(value, name, unit)


def _sensors(value: Any, kind: str) -> Sensors:
    if not isinstance(value, Sensors):
        raise EstimatorError(
            f"{kind} needs the sensors it reads: pass sensors=flexjoint.sensors.Sensors(...) "
            f"(e.g. the scenario's), got {value!r}"
        )
    return value


def sensor_delay(sensors: Sensors) -> int:
    """The one delay [ticks] of the signals an estimator reads (``q``, ``tau_s``, ``lam``).

    Raises
    ------
    EstimatorError
        The three channels have different delays.
    """
    delays = {s: getattr(sensors, s).delay for s in READ}
    if len(set(delays.values())) != 1:
        raise EstimatorError(
            f"the estimators compensate one delay, but the sensors have {delays} ticks: give "
            "q, tau_s and lam the same delay"
        )
    return delays["q"]


@dataclass(frozen=True)
class KalmanFilter:
    """The model-based filter: a steady-state Kalman filter on the controller's model.

    Attributes
    ----------
    sensors
        The sensors it reads: the variance of each reading is ``noise^2 + d^2 / 12``
        (white noise and a quantisation step ``d``), and their delay is the one it
        predicts over (docs/estimation.md).
    acceleration_noise
        Standard deviation of the model's link-acceleration error per period [rad/s^2] > 0.
    torque_noise
        Standard deviation of the rotor's torque-balance error per period [N m] > 0.
    force_noise
        Standard deviation of the drift per period of the model's error in ``lambda``
        [units of lambda] > 0; None: 1 % of the force sensor's standard deviation.
    acceleration_bias
        None, or the standard deviation of the drift per period [rad/s^2] > 0 of a
        fifth state per joint: the model's error in ``q_l''`` (for a model that is
        wrong on purpose; docs/estimation.md).
    q_variance, tau_variance, lam_variance
        Measurement variances [rad^2], [N^2 m^2], [units of lambda ^2] that replace
        the ones from ``sensors`` (None: from ``sensors``); > 0.
    """

    sensors: Sensors
    acceleration_noise: float = 0.05
    torque_noise: float = 0.005
    force_noise: float | None = None
    acceleration_bias: float | None = None
    q_variance: float | None = None
    tau_variance: float | None = None
    lam_variance: float | None = None

    kind = "kalman"

    def __post_init__(self) -> None:
        _sensors(self.sensors, "KalmanFilter")
        set_ = object.__setattr__
        set_(
            self,
            "acceleration_noise",
            _positive(self.acceleration_noise, "acceleration_noise", "rad/s^2"),
        )
        set_(self, "torque_noise", _positive(self.torque_noise, "torque_noise", "N m"))
        set_(self, "force_noise", _optional(self.force_noise, "force_noise", "units of lambda"))
        set_(
            self,
            "acceleration_bias",
            _optional(self.acceleration_bias, "acceleration_bias", "rad/s^2"),
        )
        set_(self, "q_variance", _optional(self.q_variance, "q_variance", "rad^2"))
        set_(self, "tau_variance", _optional(self.tau_variance, "tau_variance", "N^2 m^2"))
        set_(self, "lam_variance", _optional(self.lam_variance, "lam_variance", "lambda^2"))
        sensor_delay(self.sensors)

    @property
    def delay(self) -> int:
        """The delay it predicts over [control ticks] (that of its sensors)."""
        return sensor_delay(self.sensors)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready settings (the run log's ``metadata["estimator"]``)."""
        return {
            "kind": self.kind,
            "delay": self.delay,
            "acceleration_noise": self.acceleration_noise,
            "torque_noise": self.torque_noise,
            "force_noise": self.force_noise,
            "acceleration_bias": self.acceleration_bias,
            "q_variance": self.q_variance,
            "tau_variance": self.tau_variance,
            "lam_variance": self.lam_variance,
        }


@dataclass(frozen=True)
class SavitzkyGolay:
    """The model-free differentiator: a causal Savitzky-Golay fit of each read signal.

    Attributes
    ----------
    sensors
        The sensors it reads (only their delay is used: the fit is predicted that far).
    window
        Number of the latest readings fitted (an int > ``order``).
    order
        Degree of the fitted polynomial (an int >= 1).
    """

    sensors: Sensors
    window: int = 40
    order: int = 2

    kind = "savgol"

    def __post_init__(self) -> None:
        _sensors(self.sensors, "SavitzkyGolay")
        for name in ("window", "order"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise EstimatorError(f"SavitzkyGolay {name} must be a whole number, got {value!r}")
        if self.order < 1:
            raise EstimatorError(
                f"SavitzkyGolay order must be >= 1 (a rate needs a slope), got {self.order!r}"
            )
        if self.window <= self.order:
            raise EstimatorError(
                f"SavitzkyGolay window must exceed the order ({self.order}) to fit it, got "
                f"{self.window!r}"
            )
        sensor_delay(self.sensors)

    @property
    def delay(self) -> int:
        """The delay it predicts over [control ticks] (that of its sensors)."""
        return sensor_delay(self.sensors)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready settings (the run log's ``metadata["estimator"]``)."""
        return {"kind": self.kind, "delay": self.delay, "window": self.window, "order": self.order}


Settings = KalmanFilter | SavitzkyGolay


def settings_for(name: str, sensors: Sensors | None, **options: Any) -> Settings | None:
    """The estimator called ``name`` (:data:`ESTIMATORS`) for ``sensors``, with ``options``.

    ``options`` are the settings' other fields (default: their defaults); ``"none"``
    gives None. Raises :class:`EstimatorError` for an unknown name or option, or for
    an estimator without sensors.
    """
    if name not in ESTIMATORS:
        raise EstimatorError(f"unknown estimator {name!r}; use one of {list(ESTIMATORS)}")
    if name == "none":
        return None
    if sensors is None:
        raise EstimatorError(
            f"estimator {name!r} needs the sensors it reads, but this run has exact A1 signals "
            "(no sensors): use estimator='none', or give the run sensors"
        )
    cls = KalmanFilter if name == "kalman" else SavitzkyGolay
    try:
        return cls(sensors, **options)
    except TypeError:
        raise EstimatorError(
            f"{cls.__name__} has no option(s) {sorted(options)}; see its fields in "
            f"flexjoint.estimation.{cls.__name__}"
        ) from None


__all__ = [
    "ESTIMATORS",
    "READ",
    "KalmanFilter",
    "SavitzkyGolay",
    "Settings",
    "sensor_delay",
    "settings_for",
]
