"""The controller laws against the paper's formulas, computed here by hand on IRIS.

docs/equations.md cites these tests. Every expected value comes from the closed
form of Section 4 (with H11 = a1 + 2 a3 cos q2, docs/errata.md) and Table 1, not
from flexjoint: on the circle of docs/iris.md, ``L = [1, 0]^T``, ``L' = 0`` and
``J_c = [0, -2 l1 l2 sin q2]``. The references are taken after the move (t = 3 s),
where ``q_d^1 = 10 deg`` with zero derivatives and ``lambda_d = 10``.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import IRIS_RADIUS, L1, L2, Q2_STAR

import flexjoint as fj
from flexjoint.controllers.recipe import Adaptation, Robust, two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.plant.measurement import Measurement

A1, A2, A3, A4, A5, G = 0.1499, 0.0311, 0.0235, 0.6762, 0.1288, 9.81  # Table 1
GAMMA, J_M, B_M, K_S = (
    np.array([100, 50]),
    np.array([9e-6, 8e-6]),
    np.array([5.4e-4, 6.4e-4]),
    np.array([10, 8.5]),
)
I_M, B_MR = GAMMA * (GAMMA + 1) * J_M, GAMMA * (GAMMA + 1) * B_M  # the paper's reflection
K_LD, LAMBDA_L, K_I = 2.0, 25.0, 10.0
K_TD, LAMBDA_T = np.array([0.015, 0.012]), np.array([20.0, 25.0])
GAINS = {"K_lD": K_LD, "Lambda_l": LAMBDA_L, "k_I": K_I, "K_tD": K_TD, "Lambda_t": LAMBDA_T}
T, Q1_D, LAM_D = 3.0, np.deg2rad(10.0), 10.0
P_T = np.concatenate([I_M / K_S, B_MR / K_S, I_M, B_MR, [1.0]])  # [I_ts, B_ts, I_m, B_m, 1]


def D(q):
    c2 = np.cos(q[1])
    return np.array([[A1 + 2 * A3 * c2, A2 + A3 * c2], [A2 + A3 * c2, A2]])


def C(q, v):
    h = A3 * np.sin(q[1])
    return np.array([[-h * v[1], -h * (v[0] + v[1])], [h * v[0], 0.0]])


def Gr(q):
    return np.array(
        [A4 * G * np.cos(q[0]) + A5 * G * np.cos(q[0] + q[1]), A5 * G * np.cos(q[0] + q[1])]
    )


def Jc(q):
    return np.array([[0.0, -2 * L1 * L2 * np.sin(q[1])]])


def controller(**options):
    system = fj.ConstrainedRobot(
        fj.load_iris(), fj.Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS), independent=["joint1"]
    )
    ref = ConstrainedReference(
        system,
        Polynomial([-np.pi / 2], [Q1_D], 2.0),
        LAM_D,
        q_guess=np.array([-np.pi / 2, Q2_STAR]),
    )
    return two_stage(system, ref, GAINS, backend="python", **options)


def states(count=6, seed=4):
    """States on the circle: q = (q1, q2*), q' = L q1' = (q1', 0), and a force integral z."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = np.array([rng.uniform(-1.5, 0.5), Q2_STAR])
        dq = np.array([rng.normal(), 0.0])
        yield q, dq, rng.normal(size=1)


def expected_tau_sd(q, dq, z):
    """(17) on the circle: D L v1' + B v1 + G - K_lD L r_l - J_c^T (lambda_d - k_I z)."""
    L = np.array([1.0, 0.0])
    e1, de1 = q[0] - Q1_D, dq[0]
    v1, dv1 = -LAMBDA_L * e1, -LAMBDA_L * de1  # q_d^1 constant
    r = dq[0] - v1
    B = C(q, dq) @ L  # D L' + C L with L' = 0
    F_c = Jc(q).T @ (np.array([LAM_D]) - K_I * z)
    return D(q) @ L * dv1 + B * v1 + Gr(q) - K_LD * L * r - F_c, r


def test_eq17_desired_torque_matches_the_closed_form() -> None:
    motion = controller().motion
    for q, dq, z in states():
        expected, r = expected_tau_sd(q, dq, z)
        terms = motion.desired_torque(T, q, dq, z)
        np.testing.assert_allclose(terms.tau_sd, expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(terms.r, [r], rtol=1e-12, atol=1e-12)


def test_eq25_adaptive_law_with_the_true_parameters_is_eq17() -> None:
    motion = controller(adaptive=Adaptation(0.1)).motion
    P = fj.load_iris().inertial_parameters()
    for q, dq, z in states():
        expected, _ = expected_tau_sd(q, dq, z)
        np.testing.assert_allclose(
            motion.desired_torque(T, q, dq, z, P).tau_sd, expected, rtol=1e-11, atol=1e-11
        )


def test_eq31_update_law_is_minus_gamma_inv_regressor_transpose_L_r() -> None:
    # Y^1 is the Jacobian of tau_sd (25) in P_hat (tau_sd is affine in P_hat): found here by
    # unit steps of P_hat, not read from the stage
    gamma_inv = 0.1
    motion = controller(adaptive=Adaptation(gamma_inv)).motion
    P = fj.load_iris().inertial_parameters() * 1.2
    for q, dq, z in states(3):
        terms = motion.desired_torque(T, q, dq, z, P)
        Y = np.column_stack(
            [
                motion.desired_torque(T, q, dq, z, P + e).tau_sd - terms.tau_sd
                for e in np.eye(P.size)
            ]
        )
        _, r = expected_tau_sd(q, dq, z)
        L = np.array([1.0, 0.0])
        expected = -gamma_inv * (Y.T @ (L * r))
        np.testing.assert_allclose(motion.parameter_rate(T, terms), expected, atol=1e-9)


def test_eq15_remark_2_link_acceleration_matches_the_closed_form() -> None:
    # on the circle q2'' = 0 and row 1 of (1) with q2' = 0: H11 q1'' + G1 = tau_s1
    motion = controller().motion
    rng = np.random.default_rng(8)
    for q, dq, _ in states():
        tau_s = rng.normal(size=2)
        q1dd = (tau_s[0] - (C(q, dq) @ dq)[0] - Gr(q)[0]) / D(q)[0, 0]
        np.testing.assert_allclose(motion.link_acceleration(q, dq, tau_s), [q1dd, 0.0], atol=1e-10)


def signals(seed, r_scale=1.0):
    """A measurement, tau_sd, tau_sd', tau_sd'' and q'' for a torque stage; |r_t| ~ r_scale."""
    rng = np.random.default_rng(seed)
    q, dq = np.array([-0.4, Q2_STAR]), np.array([0.7, 0.0])
    tau_s, tau_sd, d1, d2, ddq = (rng.normal(size=2) for _ in range(5))
    v_t = d1 - LAMBDA_T * (tau_s - tau_sd)
    dtau_s = v_t + r_scale * rng.normal(size=2)  # r_t = tau_s' - v_t
    m = Measurement(T, q, dq, tau_s, dtau_s, np.array([9.0]), np.zeros(1))
    return m, tau_sd, d1, d2, ddq


def torque_terms(m, tau_sd, d1, d2):
    v_t = d1 - LAMBDA_T * (m.tau_s - tau_sd)
    dv_t = d2 - LAMBDA_T * (m.dtau_s - d1)
    return v_t, dv_t, m.dtau_s - v_t


def test_eq20_torque_law_matches_the_formula() -> None:
    torque = controller().torque
    for seed in range(4):
        m, tau_sd, d1, d2, ddq = signals(seed)
        v_t, dv_t, r_t = torque_terms(m, tau_sd, d1, d2)
        h_ts = I_M * ddq + B_MR * m.dq + m.tau_s
        expected = (I_M / K_S) * dv_t + (B_MR / K_S) * v_t + h_ts - K_TD * r_t
        u, _ = torque.control(m, tau_sd, d1, d2, ddq)
        np.testing.assert_allclose(u, expected, rtol=1e-12, atol=1e-12)


def Yt(dv_t, v_t, ddq, dq, tau_s):
    """Y_t at the reference signals (v_t', v_t) (docs/errata.md, erratum 5)."""
    return np.hstack([np.diag(dv_t), np.diag(v_t), np.diag(ddq), np.diag(dq), tau_s[:, None]])


@pytest.mark.parametrize("scale", [1e-4, 1.0, 30.0])
def test_eq28_eq40_per_parameter_robust_law(scale: float) -> None:
    rho, eps = 0.5 * np.abs(P_T), 0.3
    torque = controller(robust=Robust("per-parameter", rho=rho, epsilon=eps)).torque
    m, tau_sd, d1, d2, ddq = signals(1, scale)
    v_t, dv_t, r_t = torque_terms(m, tau_sd, d1, d2)
    Y = Yt(dv_t, v_t, ddq, m.dq, m.tau_s)
    w = Y.T @ r_t
    outside = np.abs(w) > eps
    # all inside the layers for a tiny r_t, else some inside and some outside
    assert outside.any() == (scale > 1e-3) and (~outside).any()
    du = np.where(outside, -rho * np.sign(w), -(rho / eps) * w)  # (40)
    u, extras = torque.control(m, tau_sd, d1, d2, ddq)
    np.testing.assert_allclose(extras["delta_u"], du, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(u, Y @ (P_T + du) - K_TD * r_t, rtol=1e-12, atol=1e-12)  # (28), (39)


@pytest.mark.parametrize("scale", [1e-4, 30.0])
def test_eq28_eq30_single_bound_robust_law(scale: float) -> None:
    rho, eps = 0.5 * np.linalg.norm(P_T), 0.3
    torque = controller(robust=Robust("single", rho=rho, epsilon=eps)).torque
    m, tau_sd, d1, d2, ddq = signals(2, scale)
    v_t, dv_t, r_t = torque_terms(m, tau_sd, d1, d2)
    Y = Yt(dv_t, v_t, ddq, m.dq, m.tau_s)
    w = Y.T @ r_t
    norm = np.linalg.norm(w)
    assert (norm > eps) == (scale > 1)  # both branches of (30) are exercised
    du = -rho * w / norm if norm > eps else -(rho / eps) * w
    u, extras = torque.control(m, tau_sd, d1, d2, ddq)
    np.testing.assert_allclose(extras["delta_u"], du, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(u, Y @ (P_T + du) - K_TD * r_t, rtol=1e-12, atol=1e-12)


def test_eq18_eq19_closed_loop_link_error_with_the_plant() -> None:
    # (12) of the plant minus (17) of the stage: the error dynamics (18) and, projected, (19)
    c = controller()
    plant = fj.Plant(c.motion.reference.system, backend="python")
    rng = np.random.default_rng(12)
    L = np.array([1.0, 0.0])
    for q, dq, z in states(4):
        terms = c.motion.desired_torque(T, q, dq, z)
        tau_s = terms.tau_sd + rng.normal(size=2)  # a torque error e_t
        ddq, lam = plant.link_dynamics(q, dq, tau_s)
        e_t, e_f = tau_s - terms.tau_sd, lam - LAM_D
        r = terms.r[0]
        dr = ddq[0] + LAMBDA_L * dq[0]  # r_l' = q1'' - v1', v1' = -Lambda_l q1'
        lhs = D(q) @ L * dr + C(q, dq) @ L * r + K_LD * L * r
        np.testing.assert_allclose(lhs, e_t + Jc(q).T @ (e_f + K_I * z), atol=1e-9)  # (18)
        A = L @ D(q) @ L
        np.testing.assert_allclose(A * dr + L @ (C(q, dq) @ L) * r + K_LD * r, L @ e_t, atol=1e-9)


def test_eq21_closed_torque_loop_with_the_plant() -> None:
    # (16) of the plant under (20), with the model's q'' of Remark 2 (the model is right):
    # I_ts r_t' + B_ts r_t + K_tD r_t = 0 for any tau_sd, tau_sd', tau_sd''
    c = controller()
    plant = fj.Plant(c.motion.reference.system, backend="python")
    rng = np.random.default_rng(21)
    for q, dq, _ in states(4):
        qm, dqm = q + 0.1 * rng.normal(size=2), dq + rng.normal(size=2)
        tau_s, dtau_s = K_S * (qm - q), K_S * (dqm - dq)
        m = Measurement(T, q, dq, tau_s, dtau_s, np.array([LAM_D]), np.zeros(1))
        tau_sd, d1, d2 = (rng.normal(size=2) for _ in range(3))
        u, _ = c.torque.control(m, tau_sd, d1, d2, c.motion.link_acceleration(q, dq, tau_s))
        xd = plant.derivative(np.concatenate([q, dq, qm, dqm]), u)
        ddtau_s = K_S * (xd[6:] - xd[2:4])  # tau_s'' = K_s (q_m'' - q_l'')
        v_t, dv_t, r_t = torque_terms(m, tau_sd, d1, d2)
        dr_t = ddtau_s - dv_t
        np.testing.assert_allclose((I_M / K_S) * dr_t + (B_MR / K_S + K_TD) * r_t, 0.0, atol=1e-9)
