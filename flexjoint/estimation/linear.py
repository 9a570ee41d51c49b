"""The Kalman filter's linear models: one flexible joint, one constraint row, their gains.

**One flexible joint** (the controller's drive of that joint), state
``s = (q_l, q_l', tau_s, tau_s')``, inputs ``(u, a)`` held over each period: ``u``
the torque sent [N m] and ``a`` the link acceleration that the controller's model
gives at the start of the period [rad/s^2] ((15), Remark 2). The rotor equation
(16), ``I_ts tau_s'' + B_ts tau_s' + h_ts = u`` with ``I_ts = I_m / K_s``,
``B_ts = B_m / K_s``, ``h_ts = I_m q_l'' + B_m q_l' + tau_s`` (erratum 2), gives

    q_l'' = a + w_a
    tau_s'' = (K_s / I_m)(u + w_u) - K_s (a + w_a) - (K_s B_m / I_m) q_l'
              - (K_s / I_m) tau_s - (B_m / I_m) tau_s'

with ``w_a`` the model's error in the link acceleration [rad/s^2] and ``w_u`` the
error in the rotor's torque balance [N m] (friction, a clipped torque), both
constant over a period (discrete white noise). The rotor angle and rate are
``q_m = q_l + tau_s / K_s`` and ``q_m' = q_l' + tau_s' / K_s`` (3): the state
holds them. Measured: ``q_l`` (the link encoder) and ``tau_s`` (the torque sensor).

**One constraint row**: the error ``b`` of the model's multiplier, a random walk
``b_{k+1} = b_k + w_b``; measured: ``lambda = lambda_model + b`` (the force sensor,
with ``lambda_model`` from the model at the estimated state).

The joints are discretised exactly for inputs held over a period (the matrix
exponential of the augmented system, as scipy's zero-order hold does). The
filter uses the steady-state gain of the textbook recursion (Kalman 1960; Simon,
*Optimal State Estimation*, Wiley 2006, ch. 5 and 7.3): predict
``P^- = Phi P Phi^T + Q``, gain ``K = P^- C^T (C P^- C^T + R)^-1``, update
``P = (I - K C) P^-``; its fixed point ``P^-`` solves the discrete algebraic
Riccati equation. :meth:`LinearBlocks.steady_prior` finds it by doubling;
tests/test_estimation_linear.py checks it against
``scipy.linalg.solve_discrete_are(Phi^T, C^T, Q, R)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

#: Measurement matrix of a joint: the link encoder reads q_l, the torque sensor tau_s.
JOINT_C = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
#: Measurement matrix of a constraint row: the force sensor reads lambda_model + b.
FORCE_C = np.array([[1.0]])


@dataclass(frozen=True, eq=False)
class LinearBlocks:
    """``m`` independent linear systems of one size, discretised at one period.

    Attributes
    ----------
    Phi
        State transitions (m, s, s).
    Gamma
        Input matrices (m, s, p) of the inputs held over a period.
    Q
        Process noise covariances (m, s, s).
    C
        Measurement matrix (r, s), shared.
    R
        Measurement noise covariances (m, r, r).
    """

    Phi: np.ndarray
    Gamma: np.ndarray
    Q: np.ndarray
    C: np.ndarray
    R: np.ndarray

    @property
    def size(self) -> int:
        """m, the number of blocks."""
        return int(self.Phi.shape[0])

    def gain(self, P_minus: np.ndarray) -> np.ndarray:
        """``K = P^- C^T (C P^- C^T + R)^-1`` (m, s, r) of prior covariances ``P^-`` (m, s, s)."""
        C = self.C
        PCt = P_minus @ C.T
        S = C @ PCt + self.R
        return np.linalg.solve(S, PCt.transpose(0, 2, 1)).transpose(0, 2, 1)

    def steady_prior(self, tol: float = 1e-13, max_iter: int = 60) -> np.ndarray:
        """The fixed point ``P^-`` (m, s, s) of the covariance recursion, by doubling.

        The structure-preserving doubling algorithm (Chu, Fan and Lin, Linear Algebra
        Appl. 396, 2005) on the filter's Riccati equation
        ``P = Phi P Phi^T - Phi P C^T (C P C^T + R)^-1 C P Phi^T + Q``:
        ``A_0 = Phi^T``, ``G_0 = C^T R^-1 C``, ``H_0 = Q`` and, with
        ``W = (I + G_k H_k)^-1``, ``A_{k+1} = A_k W A_k``,
        ``G_{k+1} = G_k + A_k W G_k A_k^T``, ``H_{k+1} = H_k + A_k^T H_k W A_k``;
        ``H_k`` converges quadratically to ``P^-``.
        """
        if self.size == 0:  # no blocks (a constraint-free model has no force rows)
            return self.Q.copy()
        C = self.C
        A = self.Phi.transpose(0, 2, 1).copy()
        G = C.T @ np.linalg.solve(self.R, np.broadcast_to(C, (self.size, *C.shape)))
        H = self.Q.copy()
        eye = np.eye(A.shape[1])
        for _ in range(max_iter):
            W = np.linalg.inv(eye + G @ H)
            At = A.transpose(0, 2, 1)
            H_next = H + At @ H @ W @ A
            G = G + A @ W @ G @ At
            A = A @ W @ A
            done = np.max(np.abs(H_next - H)) <= tol * max(1.0, float(np.max(np.abs(H_next))))
            H = H_next
            if done:
                break
        return 0.5 * (H + H.transpose(0, 2, 1))

    def steady_gain(self) -> np.ndarray:
        """The steady-state Kalman gain (m, s, r): :meth:`gain` of :meth:`steady_prior`."""
        return self.gain(self.steady_prior())


def _hold(A: np.ndarray, B: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Phi, Gamma)`` of ``x' = A x + B w`` with ``w`` held over ``period`` [s]."""
    s, p = B.shape
    M = np.zeros((s + p, s + p))
    M[:s, :s], M[:s, s:] = A, B
    E = expm(M * period)
    return E[:s, :s], E[:s, s:]


def joint_blocks(
    stiffness: np.ndarray,
    rotor_inertia: np.ndarray,
    rotor_damping: np.ndarray,
    period: float,
    acceleration_noise: np.ndarray,
    torque_noise: np.ndarray,
    r_q: np.ndarray,
    r_tau: np.ndarray,
    bias_noise: np.ndarray | None = None,
) -> LinearBlocks:
    """The joints' blocks (module docstring): inputs ``(u, a)``, noises ``(w_u, w_a)``.

    With ``bias_noise`` each block has a fifth state, the model's error ``d`` in
    ``q_l''`` (``q_l'' = a + d + w_a``, ``tau_s''`` with ``a + d`` likewise), a random
    walk of standard deviation ``bias_noise`` (m,) [rad/s^2] a period.

    Parameters
    ----------
    stiffness, rotor_inertia, rotor_damping
        ``K_s`` [N m/rad], ``I_m`` [kg m^2], ``B_m`` [N m s/rad] (m,) of the model's drives.
    period
        Control period T [s].
    acceleration_noise, torque_noise
        Standard deviations of ``w_a`` [rad/s^2] and ``w_u`` [N m] (m,).
    r_q, r_tau
        Variances of the encoder [rad^2] and torque sensor [N^2 m^2] readings (m,).
    """
    m = len(stiffness)
    size = 4 if bias_noise is None else 5
    Phi, Gamma, Q = np.zeros((m, size, size)), np.zeros((m, size, 2)), np.zeros((m, size, size))
    for j in range(m):
        K, Im, Bm = float(stiffness[j]), float(rotor_inertia[j]), float(rotor_damping[j])
        A = np.array(
            [
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [0.0, -K * Bm / Im, -K / Im, -Bm / Im],
            ]
        )
        B = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 0.0], [K / Im, -K]])
        if bias_noise is not None:  # d enters where a does
            A = np.block([[A, B[:, 1:]], [np.zeros((1, 5))]])
            B = np.vstack((B, np.zeros((1, 2))))
        Phi[j], Gamma[j] = _hold(A, B, period)
        W = np.diag([torque_noise[j] ** 2, acceleration_noise[j] ** 2])
        Q[j] = Gamma[j] @ W @ Gamma[j].T
        if bias_noise is not None:
            Q[j, 4, 4] += bias_noise[j] ** 2
    R = np.zeros((m, 2, 2))
    R[:, 0, 0], R[:, 1, 1] = r_q, r_tau
    C = JOINT_C if bias_noise is None else np.hstack((JOINT_C, np.zeros((2, 1))))
    return LinearBlocks(Phi, Gamma, Q, C, R)


def force_blocks(drift: np.ndarray, r_lam: np.ndarray) -> LinearBlocks:
    """The constraint rows' blocks: ``b`` drifts by ``drift`` (m,) standard deviations a period.

    ``r_lam`` (m,) are the variances of the force sensor's readings [units of lambda ^2].
    """
    m = len(r_lam)
    Phi = np.ones((m, 1, 1))
    Q = (np.asarray(drift, float) ** 2).reshape(m, 1, 1).copy()
    R = np.asarray(r_lam, float).reshape(m, 1, 1).copy()
    return LinearBlocks(Phi, np.zeros((m, 1, 0)), Q, FORCE_C, R)


__all__ = ["FORCE_C", "JOINT_C", "LinearBlocks", "force_blocks", "joint_blocks"]
