"""The model-free differentiator: a causal Savitzky-Golay fit, predicted over the delay.

Savitzky and Golay (Anal. Chem. 36(8), 1627-1639, 1964) fit a polynomial of
degree ``p`` by least squares to ``N`` equally spaced samples; the fit's value and
derivatives are fixed linear combinations of the samples. Evaluated at the newest
sample (or ahead of it) instead of the window's centre (Gorry, Anal. Chem. 62(6),
570-573, 1990) the filter is causal. Here, at tick k, the last ``N`` readings of
each of ``q``, ``tau_s`` and ``lambda`` are fitted over the sample times
``s = -(N - 1), ..., 0`` [ticks] and the fit is evaluated at ``s = D``: the readings
are ``D`` ticks late, so that is the present. Value and rate:

    y_hat = sum_i w0_i y_{k - N + 1 + i},   y_hat' = sum_i w1_i y_{k - N + 1 + i} / T

with ``w0 = e(D)^T V^+``, ``w1 = e'(D)^T V^+``, ``V_ik = s_i^k`` and
``e(s) = (1, s, ..., s^p)``. Exact for polynomials of degree ``<= p`` (the fit
reproduces them; tests/test_estimation_savgol.py), with no model at all. Before
``N`` readings have come the window is filled with the first one.
"""

from __future__ import annotations

import numpy as np

from flexjoint.estimation.base import Estimator, EstimatorState
from flexjoint.estimation.settings import SavitzkyGolay
from flexjoint.plant.measurement import Measurement


def savgol_weights(window: int, order: int, at: float) -> tuple[np.ndarray, np.ndarray]:
    """``(w0, w1)`` (window,): value and rate [per tick] at ``s = at`` of the degree-``order`` fit.

    The samples are at ``s = -(window - 1), ..., 0`` [ticks], oldest first.
    """
    s = np.arange(-(window - 1), 1, dtype=float)
    V = s[:, None] ** np.arange(order + 1)
    pinv = np.linalg.pinv(V)
    powers = np.arange(order + 1)
    e0 = float(at) ** powers
    e1 = np.zeros(order + 1)
    e1[1:] = powers[1:] * float(at) ** (powers[1:] - 1)
    return e0 @ pinv, e1 @ pinv


class SavitzkyGolayEstimator(Estimator):
    """:class:`~flexjoint.estimation.settings.SavitzkyGolay` for a system of ``n`` joints.

    Parameters
    ----------
    settings
        Window, order and the sensors (their delay).
    n, n_f, kappa
        Joints, flexible joints (the torque sensors) and constraint rows.
    period
        Control period T [s].
    joint_names
        The model's joints (checked against the controller's).
    """

    def __init__(
        self,
        settings: SavitzkyGolay,
        n: int,
        n_f: int,
        kappa: int,
        period: float,
        joint_names: tuple[str, ...],
    ) -> None:
        super().__init__(settings, n, n_f, kappa, period)
        self.joint_names = tuple(joint_names)
        self.window = settings.window
        self.w0, self.w1 = savgol_weights(settings.window, settings.order, self.delay)
        self.w1 = self.w1 / self.period
        self._lanes = n + n_f + kappa

    def initial(self) -> EstimatorState:  # noqa: D102
        return EstimatorState(
            0, np.zeros(self.window * self._lanes), np.zeros((self.delay + 1, self.n))
        )

    def estimate(self, m: Measurement, state: EstimatorState) -> tuple[Measurement, EstimatorState]:  # noqa: D102
        self.check_readings(m)
        y = np.concatenate((m.q, m.tau_s, m.lam))
        if state.tick == 0:
            history = np.broadcast_to(y, (self.window, self._lanes)).copy()
        else:
            history = np.empty((self.window, self._lanes))
            history[:-1] = state.x.reshape(self.window, self._lanes)[1:]
            history[-1] = y
        value, rate = self.w0 @ history, self.w1 @ history
        n, nf = self.n, self.n_f
        a, b = slice(0, n), slice(n, n + nf)
        c = slice(n + nf, self._lanes)
        out = Measurement(m.t, value[a], rate[a], value[b], rate[b], value[c], rate[c])
        return out, EstimatorState(state.tick + 1, history.ravel(), state.sent)


__all__ = ["SavitzkyGolayEstimator", "savgol_weights"]
