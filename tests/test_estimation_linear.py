"""The Kalman filter's linear blocks: the steady-state gain against scipy's Riccati solver."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from scipy.linalg import expm, solve_discrete_are

from flexjoint.estimation import KalmanEstimator, KalmanFilter, force_blocks, joint_blocks
from flexjoint.scenarios import build
from flexjoint.scenarios.sensing import iris_sensors

T = 1e-3


def _iris_joint(**kw: float) -> Any:
    # IRIS's first drive (urdf/iris.drives.toml): I_m = gamma^2 J_m, B_m = gamma^2 b_m, K_s = 10
    gamma = 100.0
    return joint_blocks(
        np.array([10.0]),
        np.array([gamma**2 * 9.0e-6]),
        np.array([gamma**2 * 5.4e-4]),
        T,
        np.array([kw.get("a", 2.0)]),
        np.array([kw.get("w", 0.5)]),
        np.array([kw.get("rq", 2.0e-10)]),
        np.array([kw.get("rt", 1.0e-4)]),
        None if "bias" not in kw else np.array([kw["bias"]]),
    )


def _dare_gain(Phi: np.ndarray, C: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    X = solve_discrete_are(Phi.T, C.T, Q, R)  # the filter's Riccati equation in scipy's form
    return X @ C.T @ np.linalg.inv(C @ X @ C.T + R)


@pytest.mark.parametrize(
    "kw", [{}, {"a": 50.0, "w": 0.01}, {"rq": 1e-6, "rt": 1e-2}, {"bias": 0.05}, {"bias": 1.0}]
)
def test_a_single_flexible_joint_has_scipys_steady_state_gain(kw: dict[str, float]) -> None:
    b = _iris_joint(**kw)
    K = b.steady_gain()[0]
    expected = _dare_gain(b.Phi[0], b.C, b.Q[0], b.R[0])
    assert np.allclose(K, expected, rtol=1e-8, atol=1e-12 * np.abs(expected).max())


def test_the_bias_state_enters_where_the_model_acceleration_does() -> None:
    b, plain = _iris_joint(bias=0.05), _iris_joint()
    assert b.Phi.shape == (1, 5, 5) and b.C.shape == (2, 5)
    assert np.allclose(b.Phi[0, :4, :4], plain.Phi[0])  # the joint itself is unchanged
    assert np.allclose(b.Phi[0, :4, 4], plain.Gamma[0, :, 1])  # d is held like a
    assert b.Phi[0, 4, 4] == 1.0 and b.Q[0, 4, 4] == pytest.approx(0.05**2)


def test_the_joint_block_is_the_exact_hold_of_the_rotor_equation() -> None:
    # built here from (16) by hand: tau_s'' = (K/I_m)(u - I_m a - B_m q' - tau_s) - (B_m/I_m) tau_s'
    K, Im, Bm = 10.0, 0.09, 5.4
    b = _iris_joint()
    A = np.zeros((6, 6))
    A[0, 1] = A[2, 3] = 1.0
    A[1, 5] = 1.0  # q'' = a
    A[3, 1], A[3, 2], A[3, 3], A[3, 4], A[3, 5] = -K * Bm / Im, -K / Im, -Bm / Im, K / Im, -K
    E = expm(A * T)
    assert np.allclose(b.Phi[0], E[:4, :4], rtol=1e-12, atol=1e-15)
    assert np.allclose(b.Gamma[0], E[:4, 4:], rtol=1e-12, atol=1e-18)


def test_a_constraint_row_has_the_closed_form_gain_of_a_random_walk() -> None:
    # b_{k+1} = b_k + w (variance q), y = b + v (variance r): P^- = (q + sqrt(q^2 + 4 q r)) / 2
    q, r = np.array([1e-6, 0.01]) ** 2, np.array([0.0082, 1e-4])
    f = force_blocks(np.sqrt(q), r)
    P = (q + np.sqrt(q * q + 4 * q * r)) / 2
    assert np.allclose(f.steady_gain()[:, 0, 0], P / (P + r), rtol=1e-9)
    for j in range(2):
        assert np.allclose(f.steady_gain()[j], _dare_gain(f.Phi[j], f.C, f.Q[j], f.R[j]), rtol=1e-8)


def test_the_filter_on_iris_uses_the_steady_state_gain_of_its_sensors() -> None:
    b = build("iris-known", 0.01, backend="python")
    sensors = iris_sensors()
    est = KalmanEstimator(KalmanFilter(sensors), b.controller.motion.system, T)
    robot = b.controller.motion.robot
    step = 2 * np.pi / 2**17
    for j in range(2):
        assert est.joints.R[j, 0, 0] == pytest.approx(step**2 / 12)  # the encoder's step
        assert est.joints.R[j, 1, 1] == pytest.approx(0.01**2)  # the torque sensor's noise
        by_hand = joint_blocks(
            robot.stiffness[j : j + 1],
            robot.rotor_inertia[j : j + 1],
            robot.rotor_damping[j : j + 1],
            T,
            np.array([2.0]),
            np.array([0.5]),
            np.array([step**2 / 12]),
            np.array([0.01**2]),
        )
        assert np.array_equal(est.joints.Phi[j], by_hand.Phi[0])  # the model's own drive
        expected = _dare_gain(est.joints.Phi[j], est.joints.C, est.joints.Q[j], est.joints.R[j])
        assert np.allclose(est.joint_gain[j], expected, rtol=1e-8)
