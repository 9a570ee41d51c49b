"""Gains designed for the arm and the control period: :func:`design_gains`.

The rule (derived in docs/gain_design.md): each joint's loop is a link of
effective inertia ``a_j`` (along the constraint, :func:`~.loops.effective_inertia`)
on a spring and a rotor, closed once per period ``T`` through the motion law (17)
and the torque law (20) with the input held. Every loop is given both poles of its
continuous-time error dynamics at one rate ``omega``:

* torque loop (21): ``(B_ts + K_tD) / I_ts = Lambda_t = omega_t``, i.e.
  ``K_tD = omega_t I_ts - B_ts``, ``I_ts = I_m / K_s``, ``B_ts = B_m / K_s``;
* motion loop (19): ``K_lD,j / a_j = Lambda_l = omega_l``, and ``k_I = omega_l``.

``omega_t`` and then ``omega_l`` of each joint are the largest rates whose sampled
loop (:func:`~.loops.joint_loops`, exact under the zero-order hold) stays stable
with every gain multiplied by 1, sqrt(``margin``) and ``margin`` (a gain margin: the
loop also survives an inertia ``margin`` times smaller than the model's). Then the
motion gains are scaled down so that no mode of ``A^-1 L^T K_lD L`` (the coupled
arm, (19)) is faster than the joints' own rates, and Lemma 1 is checked. With a
reference, the whole sampled loop (:func:`~.sampled.sampled_margin`) is checked the
same way, and the gains are lowered until it is stable.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint.controllers.errors import GainError
from flexjoint.controllers.gains import Gains, check_gains
from flexjoint.controllers.motion import ConstrainedMotionStage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.torque import JointTorqueStage
from flexjoint.controllers.tuning.cache import design_key, lookup, store
from flexjoint.controllers.tuning.explain import no_gains
from flexjoint.controllers.tuning.loops import LoopJoint, effective_inertia, loop_joints, rigid_rate
from flexjoint.controllers.tuning.sampled_split import PlantPart, split_margin
from flexjoint.controllers.tuning.search import (
    LEMMA_SPARE,
    factors,
    joint_stable,
    motion_rates,
    torque_gains,
    torque_rate,
)
from flexjoint.controllers.two_stage import DERIVATIVES, TwoStageController
from flexjoint.plant.plant import Plant
from flexjoint.system.constrained_robot import ConstrainedRobot

#: A torque rate is taken if its motion loop is at least this fraction of the fastest.
_NEAR = 0.8


def _torque_gains(omega: float, I_ts: float, B_ts: float) -> tuple[float, float]:
    """``(K_tD, Lambda_t)`` with both torque-loop poles at ``-omega`` (K_tD kept > 0)."""
    k, lam = torque_gains(np.array(omega), I_ts, B_ts)
    return float(k), float(lam)


def _configurations(
    system: ConstrainedRobot, reference: ConstrainedReference | None, q: Any, samples: int
) -> np.ndarray:
    if q is not None:
        Q = np.atleast_2d(np.asarray(q, dtype=float))
        if Q.ndim != 2 or Q.shape[1] != system.n or not np.all(np.isfinite(Q)):
            raise GainError(
                f"q must be a finite configuration ({system.n},) or configurations (N, "
                f"{system.n}) [rad], got shape {np.shape(q)}"
            )
        return Q
    if reference is None:
        raise GainError(
            "design_gains needs the arm's configurations: pass reference= (the motion to "
            "design for) or q= (one configuration or several, (N, n) [rad])"
        )
    traj = reference.trajectory
    duration = float(getattr(traj, "duration", None) or getattr(traj, "times", [1.0])[-1])
    return reference.full_configurations(np.linspace(0.0, duration, samples))


def design_gains(
    system: ConstrainedRobot,
    period: float = 1e-3,
    *,
    margin: float = 2.0,
    reference: ConstrainedReference | None = None,
    q: Any = None,
    derivatives: str = "difference",
    max_rate: float | None = None,
    samples: int = 11,
    verify: bool = True,
    cache: bool = True,
) -> Gains:
    """Motion and torque gains per joint for this arm, its drives and the control period.

    Parameters
    ----------
    system
        The controller's model of the constrained robot (its inertia and drives).
    period
        Control period T [s].
    margin
        Gain margin (> 1): the sampled loop stays stable with every gain this many times
        larger (or every inertia this many times smaller). 2 by default.
    reference
        The motion to design for: its configurations give the inertia (the smallest
        effective inertia along it counts), and the whole sampled loop is verified about
        points of it (``verify``).
    q
        Instead of a reference: a configuration (n,) or configurations (N, n) [rad].
    derivatives
        How the controller gets ``tau_sd'``, ``tau_sd''`` (``"difference"`` or ``"model"``).
    max_rate
        Upper bound [1/s] on the motion-loop rate ``omega_l`` (None: as fast as the
        margin allows).
    samples
        Number of reference times used for the inertia.
    verify
        With a reference: check the whole loop (:func:`~.sampled.sampled_margin`) with the
        gains times 1, sqrt(``margin``) and ``margin``, and lower the gains until it is stable.
    cache
        Reuse the gains designed before for the same system, configurations, reference,
        period and options (in memory, and on disk in the folder of
        :func:`~.cache.set_cache_folder` / ``FLEXJOINT_CACHE``; the key covers all
        the design reads, :mod:`~.cache`), and keep these.

    Returns
    -------
    Gains
        ``K_lD`` (n,), ``Lambda_l`` (n - kappa,), ``k_I`` (kappa,), ``K_tD`` (n,),
        ``Lambda_t`` (n,).

    Raises
    ------
    GainError
        A bad option (named), no configuration to design at, or no gains with the margin
        (the joint and the reason named).
    """
    if not isinstance(system, ConstrainedRobot):
        raise GainError(f"system must be a ConstrainedRobot, got {type(system).__name__}")
    T = _positive(period, "period [s]")
    m = _positive(margin, "margin")
    if m < 1.0:
        raise GainError(f"margin must be >= 1 (a gain margin), got {margin!r}")
    if derivatives not in DERIVATIVES:
        raise GainError(f"unknown derivatives={derivatives!r}; use one of {DERIVATIVES}")
    cap = np.inf if max_rate is None else _positive(max_rate, "max_rate [1/s]")
    Q = _configurations(system, reference, q, int(samples))
    key = None
    if cache:
        times: Any = _times(reference) if verify and reference is not None else []
        options = {"period": T, "margin": m, "derivatives": derivatives, "max_rate": cap,
                   "verify": bool(verify) and reference is not None}  # fmt: skip
        key = design_key(system, Q, reference if verify else None, times, options)
        kept = lookup(key, system.n, system.kappa)
        if kept is not None:
            return kept
    gains = _design(system, Q, reference, T, m, derivatives, cap, verify)
    if key is not None:
        store(key, gains)
    return gains


def _design(
    system: ConstrainedRobot,
    Q: np.ndarray,
    reference: ConstrainedReference | None,
    T: float,
    m: float,
    derivatives: str,
    cap: float,
    verify: bool,
) -> Gains:
    """The design of :func:`design_gains` (validated arguments, no cache)."""
    robot = system.robot
    names = list(robot.joint_names)
    a = effective_inertia(system, Q)
    loops = loop_joints(robot, a)  # joint j's loop at each damping of its link friction
    n = system.n
    K_tD, Lam_t, omega_l = np.ones(n), np.ones(n), np.zeros(n)  # rigid joints: K_tD = 1, unused
    for j in map(int, np.flatnonzero(robot.flexible)):  # rigid joints: after the loop
        d = loops[j][0]
        I_ts, B_ts = d.I_m / d.K_s, d.B_m / d.K_s
        w_t = torque_rate(d, T, m)
        if w_t == 0.0:
            what = f"no torque rate is stable (I_ts = {I_ts:.3g} s^2, B_ts = {B_ts:.3g} s)"
            raise no_gains(robot, a, j, T, m, "torque", what)
        if np.isinf(d.a):
            K_tD[j], Lam_t[j] = _torque_gains(w_t, I_ts, B_ts)
            continue
        tried = [(min(w, cap), wt) for w, wt in motion_rates(loops[j], w_t, T, derivatives, m)]
        # the fastest torque loop whose motion loop is within _NEAR of the fastest one
        top = max(w for w, _ in tried)
        best = next((w, wt) for w, wt in tried if w >= _NEAR * top)
        omega_l[j] = best[0]
        K_tD[j], Lam_t[j] = _torque_gains(best[1] or w_t, I_ts, B_ts)
        if omega_l[j] == 0.0:
            what = f"no motion rate is stable with any torque rate (a = {a[j]:.3g} kg m^2)"
            raise no_gains(robot, a, j, T, m, "motion", what)
    # a rigid joint: its motion loop alone (docs/rigid_joints.md)
    omega_l[~robot.flexible & np.isfinite(a)] = min(rigid_rate(T, factors(m)), cap)
    moving = np.isfinite(a)
    w_slow = float(omega_l[moving].min())
    omega_l[~moving] = w_slow
    K_lD = omega_l * np.where(moving, a, 0.0)
    K_lD[~moving] = w_slow * np.diag(robot.mass_matrix(Q[0]))[~moving]
    K_lD /= _coupling(system, Q, K_lD, omega_l)
    # Lemma 1: Lambda_t^2 K_tD > 1 / (4 K_lD); raise K_lD where needed (with some to spare)
    K_lD = np.maximum(K_lD, np.where(robot.flexible, LEMMA_SPARE / (4 * Lam_t**2 * K_tD), 0))
    for j in map(int, np.flatnonzero(moving & robot.flexible)):
        if not _joint_ok(loops[j], (K_lD[j], omega_l[j], K_tD[j], Lam_t[j]), T, derivatives, m):
            what = (
                f"Lemma 1 needs K_lD >= {K_lD[j]:.3g} N m s/rad, which the sampled loop does "
                "not allow (raise max_rate if you set it)"
            )
            raise no_gains(robot, a, j, T, m, "joint (Lemma 1)", what)
    gains = _assemble(system, K_lD, omega_l, w_slow, K_tD, Lam_t)
    if verify and reference is not None:
        gains = _verified(system, reference, gains, T, m, derivatives, a)
    check = check_gains(
        gains.motion,
        gains.torque,
        system=system,
        period=T,
        configurations=Q,
        derivatives=derivatives,
    )
    if not check.sampled_ok:
        radii = np.zeros(system.n) if check.sampled is None else check.sampled
        j = names.index(check.limits[0][0]) if check.limits else int(np.argmax(radii))
        raise no_gains(robot, a, j, T, m, "joint", f"the controller's sampled check fails: {check}")
    lemma = check_gains(gains.motion, gains.torque, flexible=robot.flexible)
    if not lemma.ok:
        j = int(np.argmin(lemma.margins))
        raise no_gains(robot, a, j, T, m, "joint (Lemma 1)", f"the gains fail Lemma 1 ({lemma})")
    return gains


def _joint_ok(
    ds: tuple[LoopJoint, ...], g: tuple[float, ...], T: float, derivatives: str, m: float
) -> bool:
    """True when each loop of ``ds`` (one per link damping) is stable at ``g`` times each factor."""
    return bool(joint_stable(ds, np.array([g], dtype=float), T, derivatives, m)[0])


def _positive(value: Any, name: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise GainError(f"{name} must be a number, got {value!r}") from None
    if not (np.isfinite(x) and x > 0):
        raise GainError(f"{name} must be finite and > 0, got {value!r}")
    return x


def _coupling(
    system: ConstrainedRobot, Q: np.ndarray, K_lD: np.ndarray, omega: np.ndarray
) -> float:
    """Factor (>= 1) by which the fastest mode of ``A^-1 L^T K_lD L`` exceeds the joints' rates."""
    worst = 1.0
    for q in Q:
        L = system.L(q)
        A = L.T @ system.robot.mass_matrix(q) @ L
        rates = np.linalg.eigvals(np.linalg.solve(A, L.T @ (K_lD[:, None] * L))).real
        worst = max(worst, float(rates.max() / omega.max()))
    return worst


def _assemble(
    system: ConstrainedRobot,
    K_lD: np.ndarray,
    omega_l: np.ndarray,
    w_slow: float,
    K_tD: np.ndarray,
    Lam_t: np.ndarray,
) -> Gains:
    # a dependent joint moves with every independent coordinate: its rate caps their Lambda_l
    dependent = omega_l[system.dependent]
    cap = float(dependent.min()) if dependent.size else np.inf
    return Gains.make(
        system.n,
        system.kappa,
        K_lD=K_lD,
        Lambda_l=np.minimum(omega_l[system.independent], cap),
        k_I=w_slow,
        K_tD=K_tD,
        Lambda_t=Lam_t,
    )


def _controller(
    system: ConstrainedRobot, reference: ConstrainedReference, g: Gains, T: float, derivatives: str
) -> TwoStageController:
    return TwoStageController(
        ConstrainedMotionStage(system, reference, g.motion),
        JointTorqueStage(system.robot, g.torque),
        period=T,
        derivatives=derivatives,
        allow_unstable_gains=True,
    )


def _worst(
    system: ConstrainedRobot,
    reference: ConstrainedReference,
    g: Gains,
    T: float,
    m: float,
    derivatives: str,
    parts: list[PlantPart],
) -> tuple[float, set[int]]:
    """Largest whole-loop radius over the points and the factors, and the joints unstable.

    ``parts``: the plant's side of the loop at the points (:class:`~.sampled_split.PlantPart`),
    shared by every gain set tried (the whole loop's radius as
    :func:`~.sampled.sampled_margin` gives it, by the chain rule).
    """
    worst, joints = 0.0, set()
    for f in factors(m):
        c = _controller(system, reference, _lowered(g, f, f), T, derivatives)
        sm = split_margin(c, parts)
        worst = max(worst, sm.radius)
        joints |= set(sm.joints[sm.radii >= 1.0].tolist())
    return worst, joints


def _verified(
    system: ConstrainedRobot,
    reference: ConstrainedReference,
    gains: Gains,
    T: float,
    m: float,
    derivatives: str,
    a: np.ndarray,
) -> Gains:
    """``gains`` lowered until the whole loop with them times 1, sqrt(m) and m is stable.

    Each try changes either the torque gains of the joints that dominate an unstable
    point (x0.8 or x1.25: near the Nyquist rate of a light link either can help) or
    all motion gains (x0.8), whichever lowers the largest radius most.
    """
    g = gains
    plant = Plant(system)
    first = _controller(system, reference, g, T, derivatives)
    parts = [PlantPart(first, plant, t) for t in _times(reference)]
    worst, joints = _worst(system, reference, g, T, m, derivatives, parts)
    for _ in range(16):
        if worst < 1.0:
            return g
        torque = np.ones(g.n)
        torque[sorted(joints)] = 0.8
        faster = np.where(torque < 1.0, 1.25, 1.0)
        tries = [_lowered(g, 1.0, torque), _lowered(g, 0.8, np.ones(g.n)), _lowered(g, 1.0, faster)]
        results = [_worst(system, reference, t, T, m, derivatives, parts) for t in tries]
        k = int(np.argmin([r[0] for r in results]))
        g, (worst, joints) = tries[k], results[k]
    j = min(joints) if joints else int(np.argmin(a))
    what = f"no gains found whose whole sampled loop is stable (radius {worst:.4g} at best)"
    raise no_gains(system.robot, a, j, T, m, "whole sampled", what)


def _lowered(g: Gains, motion: float, torque: float | np.ndarray) -> Gains:
    """The motion gains times ``motion``, the torque gains times ``torque`` (scalar or (n,))."""
    return Gains.make(
        g.n,
        g.kappa,
        K_lD=motion * g.motion.K_lD,
        Lambda_l=motion * g.motion.Lambda_l,
        k_I=motion * g.motion.k_I,
        K_tD=torque * g.torque.K_tD,
        Lambda_t=torque * g.torque.Lambda_t,
    )


def _times(reference: ConstrainedReference) -> np.ndarray:
    traj = reference.trajectory
    duration = float(getattr(traj, "duration", None) or getattr(traj, "times", [1.0])[-1])
    return np.linspace(0.0, duration, 3)


__all__ = ["design_gains"]
