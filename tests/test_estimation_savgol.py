"""The model-free differentiator: exact on polynomials of its order, predicted over its delay."""

from __future__ import annotations

import numpy as np
import pytest

from flexjoint.estimation import SavitzkyGolay, SavitzkyGolayEstimator, savgol_weights
from flexjoint.plant.measurement import Measurement
from flexjoint.sensors import Channel, Sensors

T = 1e-3


def _run(order: int, degree: int, delay: int, window: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Estimates of a degree-``degree`` polynomial read ``delay`` ticks late, and the truth."""
    sensors = Sensors(q=Channel(delay=delay), tau_s=Channel(delay=delay), lam=Channel(delay=delay))
    est = SavitzkyGolayEstimator(SavitzkyGolay(sensors, window, order), 1, 1, 1, T, ("j",))
    rng = np.random.default_rng(degree + 10 * order)
    coef = rng.normal(size=degree + 1)
    p = np.polynomial.Polynomial(coef)
    dp = p.deriv()
    state = est.initial()
    got, truth = [], []
    for k in range(3 * window):
        t = 0.01 + k * T  # a reading of tick k - delay
        y = np.array([p(t - delay * T)])
        m = Measurement(t, y, y * 0, 2 * y, y * 0, -y, y * 0)
        out, state = est.estimate(m, state)
        if k >= window + delay:
            got.append([out.q[0], out.dq[0], out.tau_s[0], out.dtau_s[0], out.lam[0], out.dlam[0]])
            truth.append([p(t), dp(t), 2 * p(t), 2 * dp(t), -p(t), -dp(t)])
    return np.array(got), np.array(truth)


@pytest.mark.parametrize("order", [1, 2, 3])
@pytest.mark.parametrize("delay", [0, 3])
def test_polynomials_of_its_order_are_differentiated_exactly(order: int, delay: int) -> None:
    for degree in range(order + 1):
        got, truth = _run(order, degree, delay)
        assert np.allclose(got, truth, rtol=1e-6, atol=1e-7), (order, degree)


def test_a_polynomial_of_higher_degree_is_not() -> None:
    got, truth = _run(2, 3, 0)
    assert not np.allclose(got, truth, rtol=1e-6, atol=1e-7)


def test_the_weights_are_the_least_squares_fit() -> None:
    # order 1 at s = -2, -1, 0: slope (y_0 - y_-2) / 2, value at 0 (5 y_0 + 2 y_-1 - y_-2) / 6
    w0, w1 = savgol_weights(3, 1, 0.0)
    assert np.allclose(w1, [-0.5, 0.0, 0.5])
    assert np.allclose(w0, [-1 / 6, 2 / 6, 5 / 6])
    # predicted one tick ahead: value at s = 1
    w0_ahead, _ = savgol_weights(3, 1, 1.0)
    assert np.allclose(w0_ahead, [-2 / 3, 1 / 3, 4 / 3])
