"""The estimation stage between the sensors and the controller (docs/estimation.md).

The readings of :mod:`flexjoint.sensors` go in, estimates of the A1 signals
``q_l, q_l', tau_s, tau_s', lambda, lambda'`` at the present tick come out:

* :mod:`.settings` -- :class:`KalmanFilter`, :class:`SavitzkyGolay`, :func:`settings_for`;
* :mod:`.base` -- the :class:`Estimator` interface and its :class:`EstimatorState`;
* :mod:`.linear` -- the filter's linear blocks (a joint, a constraint row) and their gains;
* :mod:`.kalman` -- the model-based filter; :mod:`.savgol` -- the model-free differentiator;
* :mod:`.binding` -- :func:`bind`, settings to the estimator of a controller's model.
"""

from __future__ import annotations

from flexjoint.estimation.base import Estimator, EstimatorState
from flexjoint.estimation.binding import bind
from flexjoint.estimation.errors import EstimatorError
from flexjoint.estimation.kalman import KalmanEstimator
from flexjoint.estimation.linear import LinearBlocks, force_blocks, joint_blocks
from flexjoint.estimation.savgol import SavitzkyGolayEstimator, savgol_weights
from flexjoint.estimation.settings import (
    ESTIMATORS,
    KalmanFilter,
    SavitzkyGolay,
    sensor_delay,
    settings_for,
)

__all__ = [
    "ESTIMATORS",
    "Estimator",
    "EstimatorError",
    "EstimatorState",
    "KalmanEstimator",
    "KalmanFilter",
    "LinearBlocks",
    "SavitzkyGolay",
    "SavitzkyGolayEstimator",
    "bind",
    "force_blocks",
    "joint_blocks",
    "savgol_weights",
    "sensor_delay",
    "settings_for",
]
