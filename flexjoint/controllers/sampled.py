"""The sampled closed loop: how stable it is at the control period (two checks).

The paper's Lemma 1 (eq. (24)) proves stability of the continuous-time loop. A
digital controller computes ``u`` once per period ``T`` and holds it (zero-order
hold); fast loops that are stable in continuous time diverge when their gain
times ``T`` over the inertia they act on passes about 2. Two checks, derived in
docs/gain_design.md:

* :func:`joint_loops` -- each joint's loop alone, linear and exact under the
  zero-order hold: the link (effective inertia ``a_j``), the spring and the
  rotor, the motion law (17), the differencing of ``tau_sd`` and the torque law
  (20) as one ``6 x 6`` tick matrix, and the two stages alone (the torque loop
  with the link held, the motion loop with an ideal torque). Cheap (microseconds
  per joint): :func:`~flexjoint.controllers.gains.check_gains` runs it when given
  a system and a period, and names the joint and the gain that limit it.
* :func:`sampled_margin` -- the whole closed loop: one control period (measure,
  controller tick, plant integrated with ``u`` held) as a map of the state on
  the constraint and the controller state, linearised by central differences
  about points of the reference; its spectral radius. Costs ``2 (7 n - kappa)``
  ticks per point (about 0.1 s per point for a 7-joint arm on the compiled
  backends).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from ..exceptions import ControllerError
from ..plant import Plant
from ..reduced import ConstrainedRobot
from .state import ControllerState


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
def _joint_plant(a: float, I_m: float, B_m: float, K_s: float, T: float) -> tuple[Any, Any]:
    """``Phi``, ``Gamma`` of one joint's link, spring and rotor over ``T`` (cached)."""
    ka = 0.0 if np.isinf(a) else K_s / a
    A = np.array(
        [[0, 1, 0, 0], [-ka, 0, ka, 0], [0, 0, 0, 1], [K_s / I_m, 0, -K_s / I_m, -B_m / I_m]]
    )
    return zoh(A, np.array([[0.0], [0.0], [0.0], [1.0 / I_m]]), T)


@dataclass(frozen=True)
class JointDrive1:
    """One joint's drive and effective link inertia, for :func:`joint_loop_matrix`.

    Attributes
    ----------
    a
        Effective link inertia [kg m^2] (``inf``: the link does not move).
    I_m, B_m, K_s
        Rotor inertia [kg m^2], rotor damping [N m s/rad], spring stiffness [N m/rad].
    """

    a: float
    I_m: float
    B_m: float
    K_s: float


def joint_loop_matrix(
    drive: JointDrive1, gains: tuple[float, float, float, float], T: float, derivatives: str
) -> np.ndarray:
    """The tick matrix of one joint's closed loop (6, 6) about rest.

    State ``(p, p', q_m, q_m', tau_sd_prev, tau_sd'_prev)`` (deviations); ``gains`` =
    ``(K_lD, Lambda_l, K_tD, Lambda_t)``. The tick: ``tau_sd`` of (17), its
    derivatives by backward differences (``"difference"``) or the chain rule through
    the model (``"model"``), ``u`` of (20); then the link ``a p'' = tau_s`` and the
    rotor ``I_m q_m'' + B_m q_m' + tau_s = u`` over ``T`` with ``u`` held.
    """
    a, I_m, B_m, K_s = drive.a, drive.I_m, drive.B_m, drive.K_s
    K_l, lam_l, K_t, lam_t = gains
    Phi, Gam = _joint_plant(a, I_m, B_m, K_s, T)
    I_ts, B_ts = I_m / K_s, B_m / K_s
    inv_a = 0.0 if np.isinf(a) else 1.0 / a
    c_v = 0.0 if np.isinf(a) else a * lam_l + K_l  # tau_sd = -c_v p' - c_p p
    c_p = 0.0 if np.isinf(a) else K_l * lam_l
    X = np.eye(6)  # row i: state component i as a function of the state (the columns)
    p, v, qm, vm, tau_prev, d1_prev = X
    s, ds = K_s * (qm - p), K_s * (vm - v)
    ddq = s * inv_a
    tau_sd = -c_v * v - c_p * p
    if derivatives == "model":
        d1 = -c_v * ddq - c_p * v
        d2 = -c_v * ds * inv_a - c_p * ddq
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


def torque_loop_radius(drive: JointDrive1, K_tD: float, Lambda_t: float, T: float) -> float:
    """Spectral radius of the torque loop alone (link held, ``tau_sd`` constant)."""
    held = JointDrive1(np.inf, drive.I_m, drive.B_m, drive.K_s)
    M = joint_loop_matrix(held, (0.0, 0.0, K_tD, Lambda_t), T, "model")
    return radius(M[2:4, 2:4])


def motion_loop_radius(a: float, K_lD: float, Lambda_l: float, T: float) -> float:
    """Spectral radius of the motion loop alone: ``a p'' = tau_sd`` held (an ideal torque)."""
    if np.isinf(a):
        return 0.0
    Phi = np.array([[1.0, T], [0.0, 1.0]])
    Gam = np.array([T * T / (2 * a), T / a])
    return radius(Phi + np.outer(Gam, [-K_lD * Lambda_l, -(a * Lambda_l + K_lD)]))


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
) -> JointLoops:
    """Per-joint sampled loop radii from the drives ``(I_m, B_m, K_s)`` and the inertias ``a_j``.

    ``gains = (K_lD, Lambda_l_j, K_tD, Lambda_t)``, each (n,) per joint (``Lambda_l``
    of the joint's independent coordinate, or the largest one for a dependent joint).
    """
    I_m, B_m, K_s = (np.asarray(d, dtype=float) for d in drives)
    n = I_m.size
    out = np.zeros((3, n))
    for j in range(n):
        d = JointDrive1(float(inertia[j]), float(I_m[j]), float(B_m[j]), float(K_s[j]))
        g = tuple(float(x[j]) for x in gains)
        out[0, j] = radius(joint_loop_matrix(d, g, T, derivatives))  # type: ignore[arg-type]
        out[1, j] = torque_loop_radius(d, g[2], g[3], T)
        out[2, j] = motion_loop_radius(d.a, g[0], g[1], T)
    return JointLoops(out[0], out[1], out[2], np.asarray(inertia, dtype=float).copy())


# ------------------------------------------------------------------ the whole loop
@dataclass(frozen=True)
class SampledMargin:
    """Spectral radius of the linearised tick map at points of the reference.

    Attributes
    ----------
    times
        The reference times [s] linearised about (N,).
    radii
        Spectral radius of the tick-map Jacobian at each time (N,); < 1 is stable.
    joints
        Index of the joint that dominates the slowest mode at each time (N,).
    """

    times: np.ndarray
    radii: np.ndarray
    joints: np.ndarray

    @property
    def radius(self) -> float:
        """The largest radius over the points."""
        return float(np.max(self.radii))

    @property
    def stable(self) -> bool:
        """True when every point's radius is below 1."""
        return bool(self.radius < 1.0)

    def rate(self, period: float) -> float:
        """Equivalent continuous decay rate ``-ln(radius) / T`` [1/s] of the slowest mode."""
        return float(-np.log(self.radius) / period)


class _TickMap:
    """One control period as a map of the loop's state ``xi`` at a fixed time t.

    ``xi = (q^1, q^1', q_m, q_m', z, tau_sd_prev, tau_sd'_prev, u_prev)``: the plant
    state on the constraint and the controller state.
    """

    def __init__(self, controller: Any, plant: Plant, t: float) -> None:
        self.c, self.p, self.t = controller, plant, float(t)
        self.sys = plant.system
        self.n, self.k, self.f = plant.n, plant.kappa, plant.system.n_free
        ref = controller.motion.reference
        q = ref.full_configuration(self.t)
        self.q2_guess = q[self.sys.dependent].copy()
        dq1 = ref.motion(self.t)[1]
        v = self.sys.L(q) @ dq1
        P = controller.state.P_hat
        self.P = P
        z0 = np.zeros(self.k)
        tau = controller.motion.desired_torque(self.t, q, v, z0, P).tau_sd
        K = plant.robot.stiffness
        x = np.concatenate([q, v, q + tau / K, v])
        state = ControllerState(z0, P, np.array(tau), np.zeros(self.n))
        u = np.asarray(controller.tick(plant.measure(self.t, x, tau), state)[0].u, dtype=float)
        self.xi0 = np.concatenate([q[self.sys.independent], dq1, x[2 * self.n :], z0, tau,
                                   np.zeros(self.n), u])  # fmt: skip

    def __call__(self, xi: np.ndarray) -> np.ndarray:
        n, k, f = self.n, self.k, self.f
        q1, dq1 = xi[:f], xi[f : 2 * f]
        rest = xi[2 * f :]
        q = self.sys.full(q1, self.sys.sigma(q1, self.q2_guess))
        v = self.sys.L(q) @ dq1
        x = np.concatenate([q, v, rest[:n], rest[n : 2 * n]])
        z, prev, dprev, u_prev = (rest[2 * n : 2 * n + k], rest[2 * n + k : 3 * n + k],
                                  rest[3 * n + k : 4 * n + k], rest[4 * n + k :])  # fmt: skip
        state = ControllerState(z, self.P, prev, dprev)
        rotor = bool(getattr(self.c, "uses_rotor_angles", False))
        m = self.p.measure(self.t, x, u_prev, rotor=rotor)
        out, new = self.c.tick(m, state)
        u = np.array(out.u, dtype=float)
        y = self.p.advance(x, u, self.c.period)
        ind = self.sys.independent
        parts = (new.z, new.tau_sd_prev, new.tau_sd_dot_prev)
        tail = [np.array(part, dtype=float) for part in parts]
        return np.concatenate([y[:n][ind], y[n : 2 * n][ind], y[2 * n :], *tail, u])


def tick_jacobian(controller: Any, plant: Plant, t: float, step: float = 1e-6) -> np.ndarray:
    """The Jacobian (7 n - kappa square) of one period's map at the reference point at ``t``.

    Central differences of relative step ``step``; the adaptive estimate ``P_hat`` is
    held at the controller's current one (a parameter, not a state).
    """
    F = _TickMap(controller, plant, t)
    xi0 = F.xi0
    J = np.empty((xi0.size, xi0.size))
    for i in range(xi0.size):
        h = step * max(1.0, abs(xi0[i]))
        e = np.zeros_like(xi0)
        e[i] = h
        J[:, i] = (F(xi0 + e) - F(xi0 - e)) / (2 * h)
    return J


def _dominant_joint(J: np.ndarray, plant: Plant) -> int:
    w, V = np.linalg.eig(J)
    vec = np.abs(V[:, int(np.argmax(np.abs(w)))])
    n, f = plant.n, plant.system.n_free
    per = np.zeros(n)
    per[plant.system.independent] += vec[:f] + vec[f : 2 * f]
    per += vec[2 * f : 2 * f + n] + vec[2 * f + n : 2 * f + 2 * n]
    return int(np.argmax(per))


def sampled_margin(
    controller: Any,
    plant: Plant | None = None,
    *,
    times: Any = None,
    samples: int = 5,
    step: float = 1e-6,
) -> SampledMargin:
    """Spectral radius of the sampled closed loop linearised about points of the reference.

    Parameters
    ----------
    controller
        A :class:`~flexjoint.controllers.two_stage.TwoStageController` (its motion
        stage's reference gives the points; its current ``P_hat`` is held).
    plant
        The plant of the loop; default a :class:`~flexjoint.plant.Plant` on the
        controller's own model (``controller.motion.system``).
    times
        Reference times [s] to linearise about; default ``samples`` times evenly over
        the reference trajectory's duration.
    step
        Relative finite-difference step.

    Raises
    ------
    ControllerError
        ``controller`` has no motion stage with a reference, or ``times`` is empty.
    """
    motion = getattr(controller, "motion", None)
    if motion is None or not hasattr(motion, "reference") or not hasattr(controller, "tick"):
        raise ControllerError(
            f"sampled_margin needs a composed controller (a motion stage with a reference), "
            f"got {type(controller).__name__}"
        )
    plant = Plant(motion.system) if plant is None else plant
    if times is None:
        traj = motion.reference.trajectory
        duration = float(getattr(traj, "duration", None) or getattr(traj, "times", [1.0])[-1])
        times = np.linspace(0.0, duration, samples)
    ts = np.atleast_1d(np.asarray(times, dtype=float))
    if ts.size == 0:
        raise ControllerError("sampled_margin needs at least one reference time")
    radii, joints = np.zeros(ts.size), np.zeros(ts.size, dtype=int)
    for i, t in enumerate(ts):
        J = tick_jacobian(controller, plant, float(t), step)
        radii[i] = radius(J)
        joints[i] = _dominant_joint(J, plant)
    return SampledMargin(ts, radii, joints)


__all__ = [
    "JointDrive1",
    "JointLoops",
    "SampledMargin",
    "effective_inertia",
    "joint_loop_matrix",
    "joint_loops",
    "motion_loop_radius",
    "radius",
    "sampled_margin",
    "tick_jacobian",
    "torque_loop_radius",
    "zoh",
]
