"""Each joint's sampled loop alone: linear, exact under the zero-order hold (docs/gain_design.md).

A joint's loop is its link (effective inertia ``a_j`` along the constraint,
:func:`effective_inertia`), its spring and its rotor, closed once per period ``T``
through the motion law (17), the differencing of ``tau_sd`` and the torque law
(20), with the input held: a ``6 x 6`` tick matrix (:func:`joint_loop_matrix`).
The two stages alone: the torque loop with the link held
(:func:`torque_loop_radius`) and the motion loop with an ideal torque
(:func:`motion_loop_radius`). Microseconds per joint:
:func:`~flexjoint.controllers.gains.check_gains` runs :func:`joint_loops` when given
a system and a period, and :func:`limiting_gain` names the gain that limits an
unstable joint; :func:`~flexjoint.controllers.tuning.design.design_gains` places the loops.
The whole coupled loop is :func:`~flexjoint.controllers.tuning.sampled.sampled_margin`.

A rigid joint (docs/rigid_joints.md) has no spring (``K_s = inf`` here,
``FlexibleJointRobot.joint_stiffness``) and no torque loop: its loop is the motion loop alone, on
an effective inertia that includes its rotor (the model's armature is in ``D``),
and ``u = tau_sd + B_m q'`` cancels its rotor damping.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from flexjoint.system.constrained_robot import ConstrainedRobot


def zoh(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``Phi = exp(A T)``, ``Gamma = int_0^T exp(A s) ds B`` of ``x' = A x + B u``, u held."""
    n, m = B.shape
    E = np.zeros((n + m, n + m))
    E[:n, :n], E[:n, n:] = A * T, B * T
    F = scipy.linalg.expm(E)
    return F[:n, :n], F[:n, n:]


def radius(M: np.ndarray) -> float:
    """Spectral radius of a square matrix (0 for an empty one)."""
    return float(np.max(np.abs(np.linalg.eigvals(M)))) if M.size else 0.0


@functools.lru_cache(maxsize=4096)
def joint_plant(
    a: float, I_m: float, B_m: float, K_s: float, T: float, c: float = 0.0
) -> tuple[Any, Any]:
    """``Phi``, ``Gamma`` of one joint's link, spring and rotor over ``T`` (cached)."""
    ka, ca = (0.0, 0.0) if np.isinf(a) else (K_s / a, c / a)
    A = np.array(
        [[0, 1, 0, 0], [-ka, -ca, ka, 0], [0, 0, 0, 1], [K_s / I_m, 0, -K_s / I_m, -B_m / I_m]]
    )
    return zoh(A, np.array([[0.0], [0.0], [0.0], [1.0 / I_m]]), T)


@dataclass(frozen=True)
class LoopJoint:
    """One joint's drive and effective link inertia, for :func:`joint_loop_matrix`.

    Attributes
    ----------
    a
        Effective link inertia [kg m^2] (``inf``: the link does not move).
    I_m, B_m, K_s
        Rotor inertia [kg m^2], rotor damping [N m s/rad], spring stiffness [N m/rad].
    c
        Link damping [N m s/rad]: the slope ``d tau_fl / d q'`` of the link friction
        (:func:`link_friction_slopes`), in the plant and in the controller's model
        (which compensates it at the measured ``q'``). 0: a frictionless link.
    """

    a: float
    I_m: float
    B_m: float
    K_s: float
    c: float = 0.0


def joint_loop_matrix(
    drive: LoopJoint, gains: tuple[float, float, float, float], T: float, derivatives: str
) -> np.ndarray:
    """The tick matrix of one joint's closed loop (6, 6) about rest.

    State ``(p, p', q_m, q_m', tau_sd_prev, tau_sd'_prev)`` (deviations); ``gains`` =
    ``(K_lD, Lambda_l, K_tD, Lambda_t)``. The tick: ``tau_sd`` of (17), its
    derivatives by backward differences (``"difference"``) or the chain rule through
    the model (``"model"``), ``u`` of (20); then the link ``a p'' + c p' = tau_s`` and
    the rotor ``I_m q_m'' + B_m q_m' + tau_s = u`` over ``T`` with ``u`` held. The
    link damping ``c`` is known to the controller: (17) adds ``c p'`` to ``tau_sd`` and
    the estimate of (15) is ``p''_hat = (tau_s - c p') / a`` (docs/friction.md).
    """
    a, I_m, B_m, K_s = drive.a, drive.I_m, drive.B_m, drive.K_s
    K_l, lam_l, K_t, lam_t = gains
    c = 0.0 if np.isinf(a) else drive.c
    Phi, Gam = joint_plant(a, I_m, B_m, K_s, T, c)
    I_ts, B_ts = I_m / K_s, B_m / K_s
    inv_a = 0.0 if np.isinf(a) else 1.0 / a
    c_v = 0.0 if np.isinf(a) else a * lam_l + K_l - c  # tau_sd = -c_v p' - c_p p
    c_p = 0.0 if np.isinf(a) else K_l * lam_l
    X = np.eye(6)  # row i: state component i as a function of the state (the columns)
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
    M = np.empty((6, 6))
    M[:4] = Phi @ X[:4] + np.outer(Gam[:, 0], u)
    M[4], M[5] = tau_sd, d1
    return M


def torque_loop_radius(drive: LoopJoint, K_tD: float, Lambda_t: float, T: float) -> float:
    """Spectral radius of the torque loop alone (link held, ``tau_sd`` constant)."""
    held = LoopJoint(np.inf, drive.I_m, drive.B_m, drive.K_s)
    M = joint_loop_matrix(held, (0.0, 0.0, K_tD, Lambda_t), T, "model")
    return radius(M[2:4, 2:4])


def motion_loop_radius(a: float, K_lD: float, Lambda_l: float, T: float) -> float:
    """Spectral radius of the motion loop alone: ``a p'' = tau_sd`` held (an ideal torque)."""
    if np.isinf(a):
        return 0.0
    Phi = np.array([[1.0, T], [0.0, 1.0]])
    Gam = np.array([T * T / (2 * a), T / a])
    return radius(Phi + np.outer(Gam, [-K_lD * Lambda_l, -(a * Lambda_l + K_lD)]))


def rigid_rate(T: float, factors: tuple[float, ...]) -> float:
    """The largest motion rate ``omega_l`` [1/s] of a rigid joint at period ``T`` [s].

    Its loop alone (``K_lD = omega_l a``, ``Lambda_l = omega_l``, an ideal torque) is
    stable with both gains times each of ``factors``; the radius depends on
    ``omega_l T`` only (``a`` cancels), so one bisection on ``omega_l T`` serves all.
    """
    lo, hi = 0.0, 4.0  # omega T = 4 is unstable for every factor >= 1

    def ok(c: float) -> bool:
        return all(motion_loop_radius(1.0, f * c, f * c, 1.0) < 1.0 for f in factors)

    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo / T


def effective_inertia(system: ConstrainedRobot, configurations: np.ndarray) -> np.ndarray:
    """Smallest effective link inertia ``a_j = 1 / (L A^-1 L^T)_jj`` (n,) [kg m^2] over q.

    ``A = L^T D L`` is the reduced inertia of (19); ``L A^-1 L^T`` is the joint
    mobility of the constrained arm, so ``a_j`` is the inertia that a torque on joint
    j alone meets with the other joints free along the constraint (``inf``: joint j
    does not move along the constraint).
    """
    Q = np.atleast_2d(np.asarray(configurations, dtype=float))
    out = np.full(system.n, np.inf)
    for q in Q:
        L = system.L(q)
        D = system.robot.mass_matrix(q)
        mob = np.diag(L @ np.linalg.solve(L.T @ D @ L, L.T))
        scale = float(np.max(np.diag(D)))
        with np.errstate(divide="ignore"):
            a = np.where(mob > 1e-9 / scale, 1.0 / np.maximum(mob, 1e-300), np.inf)
        out = np.minimum(out, a)
    return out


@dataclass(frozen=True)
class JointLoops:
    """Spectral radii of each joint's sampled loop (:func:`joint_loops`), (n,) each.

    Attributes
    ----------
    joint
        The whole joint loop (both stages and the differencing).
    torque
        The torque loop alone (link held).
    motion
        The motion loop alone (ideal torque).
    inertia
        The effective link inertias ``a_j`` [kg m^2] used.
    """

    joint: np.ndarray
    torque: np.ndarray
    motion: np.ndarray
    inertia: np.ndarray

    @property
    def worst(self) -> float:
        """The largest radius of any loop (< 1: every joint's loop is stable)."""
        return float(max(self.joint.max(), self.torque.max(), self.motion.max()))


def joint_loops(
    drives: tuple[np.ndarray, np.ndarray, np.ndarray],
    inertia: np.ndarray,
    gains: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    T: float,
    derivatives: str = "difference",
    damping: tuple[np.ndarray, ...] = (),
) -> JointLoops:
    """Per-joint sampled loop radii from the drives ``(I_m, B_m, K_s)`` and the inertias ``a_j``.

    ``gains = (K_lD, Lambda_l_j, K_tD, Lambda_t)``, each (n,) per joint (``Lambda_l``
    of the joint's independent coordinate, or the largest one for a dependent joint).
    ``damping``: link dampings (n,) [N m s/rad] to check the loops at
    (:func:`link_friction_slopes`); each joint's radius is the largest over them
    (empty: a frictionless link).
    """
    I_m, B_m, K_s = (np.asarray(d, dtype=float) for d in drives)
    n = I_m.size
    slopes = [np.asarray(c, dtype=float) for c in damping] or [np.zeros(n)]
    out = np.zeros((3, n))
    for j in range(n):
        d = LoopJoint(float(inertia[j]), float(I_m[j]), float(B_m[j]), float(K_s[j]))
        g = tuple(float(x[j]) for x in gains)
        if np.isinf(d.K_s):  # a rigid joint: the motion loop alone, no torque loop
            out[0, j] = out[2, j] = motion_loop_radius(d.a, g[0], g[1], T)
            continue
        out[1, j] = torque_loop_radius(d, g[2], g[3], T)
        if np.isinf(d.a):  # the link does not move: only the torque loop is left
            out[0, j] = out[1, j]
        else:
            out[0, j] = max(
                radius(joint_loop_matrix(_damped(d, c[j]), g, T, derivatives))  # type: ignore[arg-type]
                for c in slopes
            )
        out[2, j] = motion_loop_radius(d.a, g[0], g[1], T)
    return JointLoops(out[0], out[1], out[2], np.asarray(inertia, dtype=float).copy())


def _damped(d: LoopJoint, c: float) -> LoopJoint:
    return LoopJoint(d.a, d.I_m, d.B_m, d.K_s, float(c))


def loop_joints(robot: Any, inertia: np.ndarray) -> list[tuple[LoopJoint, ...]]:
    """Each joint's :class:`LoopJoint` at each link damping of :func:`link_friction_slopes`.

    ``robot`` a :class:`~flexjoint.model.robot.FlexibleJointRobot`, ``inertia`` its effective
    link inertias (n,) [kg m^2] (:func:`effective_inertia`); entry j is one ``LoopJoint``
    per damping (one with ``c = 0`` for a robot without link friction).
    """
    c = link_friction_slopes(robot) or (np.zeros(robot.n),)
    I_m, B_m, K_s = robot.rotor_inertia, robot.rotor_damping, robot.joint_stiffness
    return [
        tuple(LoopJoint(*map(float, (inertia[j], I_m[j], B_m[j], K_s[j], x[j]))) for x in c)
        for j in range(robot.n)
    ]


def link_friction_slopes(robot: Any) -> tuple[np.ndarray, ...]:
    """The range of the link damping ``d tau_fl / d q'`` (n,) [N m s/rad]: ``(d, d + f_c / w_l)``.

    ``tau_fl = d q' + f_c tanh(q' / w_l)`` (docs/friction.md) has the slope
    ``d + (f_c / w_l) sech^2(q' / w_l)``: ``d + f_c / w_l`` at rest, tending to ``d`` at
    speed. The sampled loops are checked at both ends. ``()`` for a robot without link
    friction (the frictionless loop).
    """
    if not getattr(robot, "has_link_friction", False):
        return ()
    d = np.asarray(robot.link_damping, dtype=float)
    high = d + np.asarray(robot.link_coulomb, dtype=float) / float(robot.link_friction_width)
    return (d, high) if np.any(high != d) else (d,)


#: The gains of one joint's loop, in the order of :func:`joint_loops`.
LOOP_GAINS: tuple[str, ...] = ("K_lD", "Lambda_l", "K_tD", "Lambda_t")


def limiting_gain(
    drives: tuple[np.ndarray, np.ndarray, np.ndarray],
    inertia: np.ndarray,
    gains: list[np.ndarray],
    j: int,
    T: float,
    derivatives: str = "difference",
    damping: tuple[np.ndarray, ...] = (),
) -> tuple[int, str, float, float]:
    """The gain that limits joint ``j``'s unstable sampled loop: ``(j, name, value, bound)``.

    For each of :data:`LOOP_GAINS` alone, the largest value below the current one
    that makes the joint's loop stable (bisection on a factor in (0, 1)); the gain
    that needs the smallest reduction limits the loop (``bound`` 0: lowering it alone
    does not help). ``damping`` as in :func:`joint_loops`.
    """
    d = LoopJoint(float(inertia[j]), *(float(x[j]) for x in drives))
    cs = [float(c[j]) for c in damping] or [0.0]
    g0 = [float(x[j]) for x in gains]

    def stable(k: int, f: float) -> bool:
        g = list(g0)
        g[k] *= f
        if np.isinf(d.K_s):  # a rigid joint: the motion loop alone
            return motion_loop_radius(d.a, g[0], g[1], T) < 1.0
        whole = (
            0.0
            if np.isinf(d.a)
            else max(
                radius(joint_loop_matrix(_damped(d, c), (g[0], g[1], g[2], g[3]), T, derivatives))
                for c in cs
            )
        )
        return whole < 1.0 and (not np.isinf(d.a) or torque_loop_radius(d, g[2], g[3], T) < 1.0)

    best: tuple[float, int] = (0.0, 2 if np.isinf(d.a) else 0)
    for k in range(4):
        lo, hi = 0.0, 1.0
        if not stable(k, 1e-3):
            continue
        lo = 1e-3
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if stable(k, mid) else (lo, mid)
        if lo > best[0]:
            best = (lo, k)
    f, k = best
    return j, LOOP_GAINS[k], g0[k], f * g0[k]


__all__ = [
    "LOOP_GAINS",
    "JointLoops",
    "LoopJoint",
    "effective_inertia",
    "joint_loop_matrix",
    "joint_loops",
    "rigid_rate",
    "limiting_gain",
    "link_friction_slopes",
    "loop_joints",
    "motion_loop_radius",
    "radius",
    "torque_loop_radius",
    "zoh",
]
