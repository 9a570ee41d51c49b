"""Regressor identities: Y^1 P = D L v' + B v + G, Y_t P_t = LHS of (16), base parameters."""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.scenarios import IRIS_Q0, iris_system, panda_table
from flexjoint.system.regressors import (
    base_parameters,
    constrained_regressor,
    slotine_li_regressor,
    torque_parameters,
    torque_regressor,
    torque_regressor_transpose_times,
)


def _state(system: fj.ConstrainedRobot, q_ref: np.ndarray, rng: np.random.Generator):
    q1 = q_ref[system.independent] + rng.uniform(-0.2, 0.2, system.n_free)
    q = system.full(q1, system.sigma(q1, q_ref[system.dependent]))
    L = system.L(q)
    return q, L @ rng.normal(size=system.n_free)


@pytest.mark.parametrize("which", ["iris", "panda"])
def test_constrained_regressor_identity(which: str) -> None:
    if which == "iris":
        system, q_ref = iris_system(), IRIS_Q0
    else:
        system, _ = panda_table()
        q_ref = system.project(np.array([0.0, -0.2, 0.0, -2.2, 0.0, 2.0, np.pi / 4]))
    rng = np.random.default_rng(3)
    P = system.robot.inertial_parameters()
    for _ in range(5):
        q, dq = _state(system, q_ref, rng)
        v1, dv1 = rng.normal(size=system.n_free), rng.normal(size=system.n_free)
        DL, B, G, _, _ = system.reduced_terms(q, dq)
        expected = DL @ dv1 + B @ v1 + G
        Y = constrained_regressor(system, q, dq, v1, dv1)
        assert Y.shape == (system.n, 10 * system.n)
        assert np.allclose(
            Y @ P, expected, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(expected).max())
        )


def test_slotine_li_matches_matrices_panda() -> None:
    robot = fj.load_example_robot("panda")
    rng = np.random.default_rng(0)
    q, dq, w, dw = (rng.normal(size=7) for _ in range(4))
    Y = slotine_li_regressor(robot, q, dq, w, dw)
    expected = robot.mass_matrix(q) @ dw + robot.coriolis_matrix(q, dq) @ w + robot.gravity(q)
    assert np.allclose(Y @ robot.inertial_parameters(), expected, atol=1e-11)


def test_torque_regressor_equals_lhs_of_16() -> None:
    robot = fj.load_iris()
    rng = np.random.default_rng(1)
    ddtau, dtau, ddq, dq, tau = (rng.normal(size=2) for _ in range(5))
    Y = torque_regressor(ddtau, dtau, ddq, dq, tau)
    I_ts = robot.rotor_inertia / robot.stiffness
    B_ts = robot.rotor_damping / robot.stiffness
    lhs = I_ts * ddtau + B_ts * dtau + robot.rotor_inertia * ddq + robot.rotor_damping * dq + tau
    assert np.allclose(Y @ torque_parameters(robot), lhs, atol=1e-14)
    r = rng.normal(size=2)
    assert np.allclose(torque_regressor_transpose_times(ddtau, dtau, ddq, dq, tau, r), Y.T @ r)


def test_base_parameters_reproduce_full_regressor() -> None:
    system = iris_system()
    basis = base_parameters(system, IRIS_Q0)
    P = system.robot.inertial_parameters()
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, dq = _state(system, IRIS_Q0, rng)
        Y = constrained_regressor(system, q, dq, rng.normal(size=1), rng.normal(size=1))
        assert np.allclose(Y[:, basis.independent] @ basis.reduce(P), Y @ P, atol=1e-12)
    # the kept columns are independent, and fewer than all 20
    assert basis.size < P.size
    P2 = basis.expand(basis.reduce(P), np.zeros(basis.dependent.size))
    assert np.allclose(basis.reduce(P2), basis.reduce(P))
