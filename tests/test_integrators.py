"""The integrators between ticks (flexjoint.plant.integrators): RK4 and DOP853's order-8 formula."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate._ivp import dop853_coefficients

from flexjoint.exceptions import SimulationError
from flexjoint.plant.integrators import RK8_A, RK8_B, integrate_interval

OMEGA = 40.0  # [rad/s] a stiff-ish oscillator: omega * h near 1 at the coarsest step below


def _oscillator(x: np.ndarray) -> np.ndarray:
    """x'' = -omega^2 x as a first-order system (x, x')."""
    return np.array([x[1], -(OMEGA**2) * x[0]])


def _exact(t: float) -> np.ndarray:
    """The closed form from (1, 0): (cos(omega t), -omega sin(omega t))."""
    return np.array([np.cos(OMEGA * t), -OMEGA * np.sin(OMEGA * t)])


def _error(method: str, h: float, duration: float = 1.0) -> float:
    x = integrate_interval(_oscillator, np.array([1.0, 0.0]), duration, method=method, max_step=h)
    return float(np.max(np.abs(x - _exact(duration))))


def test_the_rk8_tableau_is_consistent_with_dop853() -> None:
    # explicit (strictly lower triangular), weights summing to 1, row sums equal to the nodes
    assert RK8_A.shape == (12, 12) and RK8_B.shape == (12,)
    assert np.all(np.triu(RK8_A) == 0.0)
    assert RK8_B.sum() == pytest.approx(1.0, abs=1e-14)
    nodes = dop853_coefficients.C[:12]
    np.testing.assert_allclose(RK8_A.sum(axis=1), nodes, atol=1e-14)


@pytest.mark.parametrize(("method", "order"), [("rk4", 4), ("rk8", 8)])
def test_the_global_error_falls_with_the_order_of_the_method(method: str, order: int) -> None:
    h = 0.02 if method == "rk8" else 0.005
    coarse, fine = _error(method, h), _error(method, h / 2)
    assert fine < coarse
    # halving the step divides the global error by about 2^order
    assert 2 ** (order - 1) < coarse / fine < 2 ** (order + 1), (coarse, fine)


def test_rk8_with_steps_four_times_longer_beats_rk4() -> None:
    # the trade the native loop's Panda benchmark makes: 12 evaluations a step instead of 4
    assert _error("rk8", 0.02) < _error("rk4", 0.005) / 10


def test_rk8_refuses_bad_steps() -> None:
    with pytest.raises(SimulationError, match="max_step"):
        integrate_interval(_oscillator, np.array([1.0, 0.0]), 0.1, method="rk8", max_step=0.0)
