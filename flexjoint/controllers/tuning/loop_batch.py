"""Many joint loops at once: the tick matrices of :mod:`~.loops` for a batch of gains.

:func:`~flexjoint.controllers.tuning.design.design_gains` searches, per joint, the largest
rates whose sampled loop is stable; each try is a handful of 6 x 6 tick matrices
(:func:`~.loops.joint_loop_matrix`) and their eigenvalues. Built one at a time in
Python, that search was most of a 7-joint arm's design (docs/gain_design.md,
"What it costs"). Here the same matrices are built for a whole batch of gains with
the same arithmetic, entry by entry (so each equals the one of
:func:`~.loops.joint_loop_matrix` exactly; ``tests/test_loop_batch.py``), and their
spectral radii come from one stacked eigenvalue call.
"""

from __future__ import annotations

import numpy as np

from flexjoint.controllers.tuning.loops import LoopJoint, joint_plant


def loop_matrices(drive: LoopJoint, gains: np.ndarray, T: float, derivatives: str) -> np.ndarray:
    """:func:`~.loops.joint_loop_matrix` for each row of ``gains`` (..., 4): shape (..., 6, 6).

    ``gains[..., :]`` = ``(K_lD, Lambda_l, K_tD, Lambda_t)`` [N m s/rad, 1/s, s, 1/s].
    """
    G = np.asarray(gains, dtype=float)
    a, I_m, B_m, K_s = drive.a, drive.I_m, drive.B_m, drive.K_s
    K_l, lam_l, K_t, lam_t = (G[..., i, None] for i in range(4))  # (..., 1) each
    c = 0.0 if np.isinf(a) else drive.c
    Phi, Gam = joint_plant(a, I_m, B_m, K_s, T, c)
    I_ts, B_ts = I_m / K_s, B_m / K_s
    inv_a = 0.0 if np.isinf(a) else 1.0 / a
    zero = np.zeros_like(K_l)
    c_v = zero if np.isinf(a) else a * lam_l + K_l - c
    c_p = zero if np.isinf(a) else K_l * lam_l
    X = np.eye(6)
    p, v, qm, vm, tau_prev, d1_prev = X
    s, ds = K_s * (qm - p), K_s * (vm - v)
    ddq = (s - c * v) * inv_a
    tau_sd = -c_v * v - c_p * p
    if derivatives != "difference":  # "model" or "model-backward": the chain rule
        d1 = -c_v * ddq - c_p * v
        d2 = -c_v * (ds - c * ddq) * inv_a - c_p * ddq
    else:
        d1 = (tau_sd - tau_prev) / T
        d2 = (d1 - d1_prev) / T
    v_t = d1 - lam_t * (s - tau_sd)
    dv_t = d2 - lam_t * (ds - d1)
    u = I_ts * dv_t + B_ts * v_t + I_m * ddq + B_m * v + s - K_t * (ds - v_t)
    M = np.empty(G.shape[:-1] + (6, 6))
    M[..., :4, :] = Phi @ X[:4] + Gam[:, 0, None] * u[..., None, :]
    M[..., 4, :], M[..., 5, :] = tau_sd, d1
    return M


def radii(M: np.ndarray) -> np.ndarray:
    """Spectral radius of each square matrix of a stack (..., k, k): shape (...)."""
    if M.size == 0:
        return np.zeros(M.shape[:-2])
    return np.max(np.abs(np.linalg.eigvals(M)), axis=-1)


def loop_radii(drive: LoopJoint, gains: np.ndarray, T: float, derivatives: str) -> np.ndarray:
    """Spectral radius of each joint loop of :func:`loop_matrices` (...)."""
    return radii(loop_matrices(drive, gains, T, derivatives))


def torque_radii(drive: LoopJoint, K_tD: np.ndarray, Lambda_t: np.ndarray, T: float) -> np.ndarray:
    """:func:`~.loops.torque_loop_radius` for each pair of ``K_tD``, ``Lambda_t`` (same shape)."""
    held = LoopJoint(np.inf, drive.I_m, drive.B_m, drive.K_s)
    K, L = np.broadcast_arrays(np.asarray(K_tD, dtype=float), np.asarray(Lambda_t, dtype=float))
    zero = np.zeros_like(K)
    M = loop_matrices(held, np.stack([zero, zero, K, L], axis=-1), T, "model")
    return radii(M[..., 2:4, 2:4])


__all__ = ["loop_matrices", "loop_radii", "radii", "torque_radii"]
