"""Trajectories: boundary conditions and derivatives against finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from reference.trajectories import polynomial_reference, spline_reference

from flexjoint.controllers.errors import TrajectoryError
from flexjoint.controllers.trajectories import Polynomial, Spline


@pytest.mark.parametrize("order", [5, 9])
def test_polynomial_ends_and_derivatives(order: int) -> None:
    p = Polynomial([-np.pi / 2], [np.deg2rad(10)], 2.0, order=order)
    assert np.allclose(p.evaluate(0.0)[0], -np.pi / 2)
    assert np.allclose(p.evaluate(2.0)[0], np.deg2rad(10))
    assert np.allclose(p.evaluate(5.0)[1:], 0.0)
    vanishing = 2 if order == 5 else 4
    for t in (1e-9, 2.0 - 1e-9):
        assert np.allclose(p.evaluate(t)[1 : vanishing + 1], 0.0, atol=1e-6)
    h = 1e-5
    for t in (0.3, 1.0, 1.7):
        for d in range(4):
            fd = (p.evaluate(t + h)[d] - p.evaluate(t - h)[d]) / (2 * h)
            assert np.allclose(fd, p.evaluate(t)[d + 1], rtol=1e-5, atol=1e-5)
    # the quintic's jerk jumps where it starts: the C^4 polynomial's does not
    jerk0 = p.evaluate(1e-6)[3]
    assert (abs(jerk0[0]) > 1.0) == (order == 5)


def test_spline_derivatives() -> None:
    t = np.linspace(0, 2, 41)
    s = Spline(t, np.column_stack([np.sin(t), np.cos(2 * t)]))
    h = 1e-5
    for tt in (0.5, 1.2):
        for d in range(4):
            fd = (s.evaluate(tt + h)[d] - s.evaluate(tt - h)[d]) / (2 * h)
            assert np.allclose(fd, s.evaluate(tt)[d + 1], rtol=1e-4, atol=1e-4)


def test_bad_trajectories() -> None:
    with pytest.raises(TrajectoryError, match="duration"):
        Polynomial([0.0], [1.0], -1.0)
    with pytest.raises(TrajectoryError, match="order"):
        Polynomial([0.0], [1.0], 1.0, order=7)
    with pytest.raises(TrajectoryError):
        Polynomial([0.0, 1.0], [1.0], 1.0)
    with pytest.raises(TrajectoryError, match="increase"):
        Spline(np.array([0, 1, 1, 2, 3, 4.0]), np.zeros(6))


@pytest.mark.parametrize("order", [5, 9])
def test_fast_polynomial_matches_term_by_term_reference(order: int) -> None:
    p = Polynomial([0.3, -1.0], [1.2, 0.5], 1.7, order=order)
    # rounding scale of each derivative: its polynomial's coefficients times the step
    scale = np.array([1.0, 1.7**-1, 1.7**-2, 1.7**-3, 1.7**-4])[:, None] * 1e3 * 1.5
    for t in np.linspace(-0.5, 2.2, 57):
        assert np.all(np.abs(p.evaluate(t) - polynomial_reference(p, t)) <= 1e-13 * scale)


def test_fast_spline_matches_scipy_bspline() -> None:
    t = np.linspace(0.0, 4.0, 161)
    values = np.column_stack([np.sin(t + i) * (1 + i) for i in range(6)])
    s = Spline(t, values)
    for tt in np.concatenate([np.linspace(-0.1, 4.1, 97), t[1:-1], t[1:-1] + 1e-9]):
        ref = spline_reference(s, float(tt))
        scale = np.abs(ref).max(axis=1, keepdims=True) + 1.0
        assert np.all(np.abs(s.evaluate(float(tt)) - ref) <= 1e-9 * scale)


def test_positions_match_evaluate_row_zero():
    from flexjoint.controllers.trajectories import Trajectory

    times = np.array([-0.5, 0.0, 0.3, 1.0, 1.7, 2.0, 3.0])
    for traj in (
        Polynomial([0.1, -0.2], [1.0, 0.5], 2.0),
        Polynomial([0.1], [1.0], 2.0, order=9),
    ):
        rows = np.array([traj.evaluate(float(t))[0] for t in times])
        assert np.max(np.abs(traj.positions(times) - rows)) < 1e-14
        # the base class's loop gives the same
        assert np.array_equal(Trajectory.positions(traj, times), rows)
