"""The sampled closed loop: how stable it is at the control period (two checks).

The paper's Lemma 1 (eq. (24)) proves stability of the continuous-time loop. A
digital controller computes ``u`` once per period ``T`` and holds it (zero-order
hold); fast loops that are stable in continuous time diverge when their gain
times ``T`` over the inertia they act on passes about 2. Two checks, derived in
docs/gain_design.md:

* :func:`~flexjoint.controllers.tuning.loops.joint_loops` -- each joint's loop alone,
  linear and exact under the zero-order hold (link, spring, rotor, the laws (17)
  and (20), the differencing of ``tau_sd``). Cheap (microseconds per joint):
  :func:`~flexjoint.controllers.gains.check_gains` runs it when given a system and
  a period, and names the joint and the gain that limit it.
* :func:`sampled_margin` -- the whole closed loop: one control period (measure,
  controller tick, plant integrated with ``u`` held) as a map of the state on
  the constraint and the controller state, linearised by central differences
  about points of the reference; its spectral radius. Costs ``2 (5 n + 2 n_f - kappa)``
  ticks per point (about 0.1 s per point for a 7-joint arm on the compiled
  backends).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.controllers.state import ControllerState
from flexjoint.controllers.tuning.loops import radius
from flexjoint.exceptions import ControllerError
from flexjoint.plant.plant import Plant


def reference_configurations(reference: Any, samples: int = 5) -> np.ndarray:
    """Configurations (samples, n) [rad] of ``reference`` evenly over its trajectory's duration."""
    traj = reference.trajectory
    duration = float(getattr(traj, "duration", None) or getattr(traj, "times", [1.0])[-1])
    Q = reference.full_configurations(np.linspace(0.0, duration, samples))
    reference.reset()  # leave the warm start of sigma where the controller expects it
    return Q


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


class TickMap:
    """One control period as a map of the loop's state ``xi`` at a fixed time t.

    ``xi = (q^1, q^1', q_m, q_m', z, tau_sd_prev, tau_sd'_prev, u_prev)``: the plant
    state on the constraint and the controller state (``q_m``, ``q_m'`` of the n_f
    flexible joints, docs/rigid_joints.md).
    """

    def __init__(self, controller: Any, plant: Plant, t: float) -> None:
        self.c, self.p, self.t = controller, plant, float(t)
        self.sys = plant.system
        self.n, self.k, self.f = plant.n, plant.kappa, plant.system.n_free
        self.nf, fl = plant.n_flexible, plant.robot.flexible_index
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
        x = np.concatenate([q, v, q[fl] + tau[fl] / K, v[fl]])
        state = ControllerState(z0, P, np.array(tau), np.zeros(self.n))
        u = np.asarray(controller.tick(plant.measure(self.t, x, tau), state)[0].u, dtype=float)
        self.xi0 = np.concatenate([q[self.sys.independent], dq1, x[2 * self.n :], z0, tau,
                                   np.zeros(self.n), u])  # fmt: skip

    def __call__(self, xi: np.ndarray) -> np.ndarray:
        n, k, f, nf = self.n, self.k, self.f, self.nf
        q1, dq1 = xi[:f], xi[f : 2 * f]
        rotors, c = xi[2 * f : 2 * f + 2 * nf], xi[2 * f + 2 * nf :]
        q = self.sys.full(q1, self.sys.sigma(q1, self.q2_guess))
        v = self.sys.L(q) @ dq1
        x = np.concatenate([q, v, rotors])
        z, prev, dprev, u_prev = c[:k], c[k : k + n], c[k + n : k + 2 * n], c[k + 2 * n :]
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
    """The Jacobian (5 n + 2 n_f - kappa square) of one period's map at the reference at ``t``.

    Central differences of relative step ``step``; the adaptive estimate ``P_hat`` is
    held at the controller's current one (a parameter, not a state).
    """
    F = TickMap(controller, plant, t)
    xi0 = F.xi0
    J = np.empty((xi0.size, xi0.size))
    for i in range(xi0.size):
        h = step * max(1.0, abs(xi0[i]))
        e = np.zeros_like(xi0)
        e[i] = h
        J[:, i] = (F(xi0 + e) - F(xi0 - e)) / (2 * h)
    return J


def dominant_joint(J: np.ndarray, plant: Plant) -> int:
    w, V = np.linalg.eig(J)
    vec = np.abs(V[:, int(np.argmax(np.abs(w)))])
    n, f, nf = plant.n, plant.system.n_free, plant.n_flexible
    per = np.zeros(n)
    per[plant.system.independent] += vec[:f] + vec[f : 2 * f]
    per[plant.robot.flexible_index] += vec[2 * f : 2 * f + nf] + vec[2 * f + nf : 2 * f + 2 * nf]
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
        The plant of the loop; default a :class:`~flexjoint.plant.plant.Plant` on the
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
        joints[i] = dominant_joint(J, plant)
    return SampledMargin(ts, radii, joints)


__all__ = ["SampledMargin", "reference_configurations", "sampled_margin", "tick_jacobian"]
