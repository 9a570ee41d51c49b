"""One function from an estimator's settings to the estimator of a controller's model."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from flexjoint.estimation.base import Estimator
from flexjoint.estimation.errors import EstimatorError
from flexjoint.estimation.kalman import KalmanEstimator
from flexjoint.estimation.savgol import SavitzkyGolayEstimator
from flexjoint.estimation.settings import ESTIMATORS, KalmanFilter, SavitzkyGolay

if TYPE_CHECKING:
    from flexjoint.system.constrained_robot import ConstrainedRobot


def bind(
    settings: Any, system: ConstrainedRobot, period: float, backend: str = "auto"
) -> Estimator | None:
    """The estimator of ``settings`` on ``system`` (the controller's model) at ``period`` [s].

    ``settings`` is a :class:`~flexjoint.estimation.settings.KalmanFilter`, a
    :class:`~flexjoint.estimation.settings.SavitzkyGolay`, or ``"none"``/None (no
    estimator: None). ``backend`` is the Kalman filter's
    (:class:`~flexjoint.estimation.kalman.KalmanEstimator`: ``"auto"``, ``"native"``
    or ``"python"``); the Savitzky-Golay differentiator runs in Python.

    Raises
    ------
    EstimatorError
        Anything else (an estimator's name alone does not say which sensors it reads).
    """
    if settings is None or settings == "none":
        return None
    if isinstance(settings, KalmanFilter):
        return KalmanEstimator(settings, system, period, backend=backend)
    if isinstance(settings, SavitzkyGolay):
        robot = system.robot
        return SavitzkyGolayEstimator(
            settings, system.n, robot.n_flexible, system.kappa, period, tuple(robot.joint_names)
        )
    if isinstance(settings, str) and settings in ESTIMATORS:
        cls = "KalmanFilter" if settings == "kalman" else "SavitzkyGolay"
        raise EstimatorError(
            f"estimator={settings!r} needs the sensors it reads: pass "
            f"flexjoint.estimation.{cls}(sensors) (or settings_for({settings!r}, sensors))"
        )
    raise EstimatorError(
        f"estimator must be 'none', a KalmanFilter or a SavitzkyGolay, got {settings!r}"
    )


__all__ = ["bind"]
