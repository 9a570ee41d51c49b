"""Controller gains, validated against the robot, and the Lemma 1 gain check."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.controllers.errors import GainError
from flexjoint.controllers.tuning.loops import (
    effective_inertia,
    joint_loops,
    limiting_gain,
    link_friction_slopes,
)


def diagonal(value: Any, size: int, name: str, *, allow_zero: bool = False) -> np.ndarray:
    """A gain as its diagonal (size,): a scalar, a (size,) vector or a diagonal matrix.

    Raises
    ------
    GainError
        Wrong shape, a non-diagonal matrix, or a non-positive/non-finite entry.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise GainError(f"{name} must be numbers, got {value!r}") from None
    if arr.ndim == 2:
        if arr.shape != (size, size) or np.any(arr - np.diag(np.diag(arr))):
            raise GainError(f"{name} must be diagonal ({size}, {size}), got shape {arr.shape}")
        arr = np.diag(arr).copy()
    elif arr.ndim == 0:
        arr = np.full(size, float(arr))
    if arr.shape != (size,):
        raise GainError(
            f"{name} must be a scalar or have {size} entries (one per "
            f"{'joint' if name in ('K_lD', 'K_tD', 'Lambda_t') else 'coordinate'}), got shape "
            f"{arr.shape}"
        )
    ok = np.isfinite(arr) & ((arr >= 0) if allow_zero else (arr > 0))
    if not np.all(ok):
        bound = ">= 0" if allow_zero else "> 0"
        raise GainError(f"{name} entries must be finite and {bound}, got {arr.tolist()}")
    return arr


def frozen_vector(value: Any, name: str, *, allow_zero: bool = False) -> np.ndarray:
    """A read-only copy of a 1-D gain vector, validated like :func:`diagonal`.

    Raises
    ------
    GainError
        Not 1-D, or an entry non-finite or not > 0 (>= 0 with ``allow_zero``).
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise GainError(f"{name} must be numbers, got {value!r}") from None
    if arr.ndim != 1:
        raise GainError(
            f"{name} must be a 1-D array of diagonal entries, got shape {arr.shape}; "
            "build gains with MotionGains.make / TorqueGains.make to broadcast scalars"
        )
    arr = diagonal(arr, arr.size, name, allow_zero=allow_zero).copy()
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class MotionGains:
    """Gains of the constrained motion stage (17)/(25).

    Attributes
    ----------
    K_lD
        Velocity-error gain (n,) [N m s/rad] (diagonal of the n x n K_lD).
    Lambda_l
        Position-error gain (n - kappa,) [1/s].
    k_I
        Force-integral gain (kappa,) [1/s].
    """

    K_lD: np.ndarray
    Lambda_l: np.ndarray
    k_I: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "K_lD", frozen_vector(self.K_lD, "K_lD"))
        object.__setattr__(self, "Lambda_l", frozen_vector(self.Lambda_l, "Lambda_l"))
        object.__setattr__(self, "k_I", frozen_vector(self.k_I, "k_I", allow_zero=True))
        if self.Lambda_l.size + self.k_I.size != self.K_lD.size:
            raise GainError(
                f"Lambda_l ({self.Lambda_l.size}) and k_I ({self.k_I.size}) entries must add up "
                f"to the {self.K_lD.size} joints of K_lD (n - kappa and kappa)"
            )

    @classmethod
    def make(cls, n: int, kappa: int, K_lD: Any, Lambda_l: Any, k_I: Any = 0.0) -> MotionGains:
        """Validate and broadcast gains for an arm of n joints and kappa constraint rows."""
        return cls(
            diagonal(K_lD, n, "K_lD"),
            diagonal(Lambda_l, n - kappa, "Lambda_l"),
            diagonal(k_I, kappa, "k_I", allow_zero=True),
        )


@dataclass(frozen=True)
class TorqueGains:
    """Gains of the joint torque stage (20)/(28).

    Attributes
    ----------
    K_tD
        Torque-rate error gain (n,) [N m s/(N m)] = [s].
    Lambda_t
        Torque error gain (n,) [1/s].
    """

    K_tD: np.ndarray
    Lambda_t: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "K_tD", frozen_vector(self.K_tD, "K_tD"))
        object.__setattr__(self, "Lambda_t", frozen_vector(self.Lambda_t, "Lambda_t"))
        if self.K_tD.size != self.Lambda_t.size:
            raise GainError(
                f"K_tD has {self.K_tD.size} entries but Lambda_t {self.Lambda_t.size}; "
                "give one per joint"
            )

    @classmethod
    def make(cls, n: int, K_tD: Any, Lambda_t: Any) -> TorqueGains:
        """Validate and broadcast gains for an arm of n joints."""
        return cls(diagonal(K_tD, n, "K_tD"), diagonal(Lambda_t, n, "Lambda_t"))


#: The keys of a gain mapping (:meth:`Gains.from_mapping`); ``k_I`` may be left out (0).
GAIN_KEYS: tuple[str, ...] = ("K_lD", "Lambda_l", "k_I", "K_tD", "Lambda_t")


@dataclass(frozen=True)
class Gains:
    """The gains of a two-stage controller: motion stage and torque stage together.

    Attributes
    ----------
    motion
        :class:`MotionGains` (K_lD, Lambda_l, k_I) of the motion stage.
    torque
        :class:`TorqueGains` (K_tD, Lambda_t) of the torque stage (unused by
        the rigid baseline, which has no torque loop).
    """

    motion: MotionGains
    torque: TorqueGains

    def __post_init__(self) -> None:
        if not isinstance(self.motion, MotionGains):
            raise GainError(
                f"Gains.motion must be a MotionGains, got {type(self.motion).__name__}; "
                "build both with Gains.make(n, kappa, ...)"
            )
        if not isinstance(self.torque, TorqueGains):
            raise GainError(
                f"Gains.torque must be a TorqueGains, got {type(self.torque).__name__}; "
                "build both with Gains.make(n, kappa, ...)"
            )
        if self.motion.K_lD.size != self.torque.K_tD.size:
            raise GainError(
                f"K_lD has {self.motion.K_lD.size} entries but K_tD {self.torque.K_tD.size}: "
                "motion and torque gains must be for the same number of joints"
            )

    @property
    def n(self) -> int:
        """Number of joints the gains are for."""
        return int(self.motion.K_lD.size)

    @property
    def kappa(self) -> int:
        """Number of constraint rows the gains are for."""
        return int(self.motion.k_I.size)

    @classmethod
    def make(
        cls,
        n: int,
        kappa: int,
        *,
        K_lD: Any,
        Lambda_l: Any,
        k_I: Any = 0.0,
        K_tD: Any,
        Lambda_t: Any,
    ) -> Gains:
        """Validate and broadcast the five gains for n joints and kappa constraint rows.

        Scalars are broadcast; vectors give one entry per joint (``K_lD``,
        ``K_tD``, ``Lambda_t``: n), per independent coordinate (``Lambda_l``:
        n - kappa) or per constraint row (``k_I``: kappa). Units as in
        :class:`MotionGains` and :class:`TorqueGains`.
        """
        return cls(
            MotionGains.make(n, kappa, K_lD, Lambda_l, k_I),
            TorqueGains.make(n, K_tD, Lambda_t),
        )

    @classmethod
    def from_mapping(cls, gains: Mapping[str, Any], n: int, kappa: int) -> Gains:
        """:meth:`make` from a mapping with the keys of :data:`GAIN_KEYS`.

        Raises
        ------
        GainError
            A key missing (``k_I`` may be left out: 0) or not one of :data:`GAIN_KEYS`.
        """
        if not isinstance(gains, Mapping):
            raise GainError(
                f"gains must be a Gains or a mapping with keys {list(GAIN_KEYS)}, "
                f"got {type(gains).__name__}"
            )
        unknown = sorted(set(gains) - set(GAIN_KEYS))
        if unknown:
            raise GainError(f"unknown gain name(s) {unknown}; use {list(GAIN_KEYS)}")
        missing = [k for k in GAIN_KEYS if k != "k_I" and k not in gains]
        if missing:
            raise GainError(
                f"gains {missing} missing; give all of {list(GAIN_KEYS)} (k_I may be left out: 0)"
            )
        return cls.make(n, kappa, **dict(gains))

    def as_dict(self) -> dict[str, np.ndarray]:
        """The five gains by name (:data:`GAIN_KEYS`); :meth:`from_mapping` inverts it."""
        m, t = self.motion, self.torque
        return {
            "K_lD": m.K_lD,
            "Lambda_l": m.Lambda_l,
            "k_I": m.k_I,
            "K_tD": t.K_tD,
            "Lambda_t": t.Lambda_t,
        }

    def check(self) -> GainCheck:
        """The Lemma 1 check of these gains (:func:`check_gains`)."""
        return check_gains(self.motion, self.torque)


@dataclass(frozen=True)
class GainCheck:
    """Result of the gain check: Lemma 1 and, when given a system and a period, the sampled loop.

    Attributes
    ----------
    margins
        Per joint ``Lambda_t,i^2 K_tD,i - 1 / (4 K_lD,i)`` (n,); all > 0 passes Lemma 1.
    q_min_eig
        Smallest eigenvalue of Q of eq. (24) (> 0 iff Lemma 1 passes).
    sampled
        Spectral radius of each joint's sampled loop (n,) under the zero-order hold
        (:func:`~flexjoint.controllers.tuning.loops.joint_loops`; < 1 is stable), or None
        when no system and period were given.
    period
        The control period [s] of ``sampled`` (None without it).
    limits
        For each joint whose sampled loop is unstable: ``(joint, gain name, value,
        largest stable value)`` of the gain that limits it (the one that needs the
        smallest reduction).
    """

    margins: np.ndarray
    q_min_eig: float
    sampled: np.ndarray | None = None
    period: float | None = None
    limits: tuple[tuple[str, str, float, float], ...] = ()

    @property
    def lemma_ok(self) -> bool:
        """True when Q > 0 (Lemma 1, the continuous-time loop)."""
        return bool(np.all(self.margins > 0))

    @property
    def sampled_ok(self) -> bool:
        """True when every joint's sampled loop is stable (or it was not checked)."""
        return self.sampled is None or bool(np.all(self.sampled < 1.0))

    @property
    def ok(self) -> bool:
        """True when Lemma 1 passes and the sampled loops (if checked) are stable."""
        return self.lemma_ok and self.sampled_ok

    @property
    def advice(self) -> str:
        """What to change when the check fails."""
        if not self.sampled_ok:
            return (
                "; ".join(
                    f"lower {gain} of joint {joint!r} below {best:.4g} (it is {value:.4g})"
                    for joint, gain, value, best in self.limits
                )
                + " (or design the gains: flexjoint.controllers.tuning.design.design_gains)"
            )
        return "raise Lambda_t or K_tD or K_lD"

    def __str__(self) -> str:
        verdict = "passes" if self.lemma_ok else "FAILS"
        text = (
            f"Lemma 1 {verdict}: margins Lambda_t K_tD Lambda_t - K_lD^-1/4 = "
            f"{np.array2string(self.margins, precision=4)}, lambda_min(Q) = {self.q_min_eig:.4g}"
        )
        if self.sampled is not None:
            verdict = "stable" if self.sampled_ok else "UNSTABLE"
            text += (
                f"; sampled loop at T = {self.period:g} s {verdict}: joint spectral radii "
                f"{np.array2string(self.sampled, precision=4)}"
            )
            for joint, gain, value, best in self.limits:
                text += f"; joint {joint!r} is limited by {gain} = {value:.4g} (stable below "
                text += f"{best:.4g})"
        return text


def check_gains(
    motion: MotionGains,
    torque: TorqueGains,
    *,
    system: Any = None,
    period: float | None = None,
    configurations: Any = None,
    derivatives: str = "difference",
    flexible: Any = None,
) -> GainCheck:
    """Check Lemma 1 and, given ``system`` and ``period``, each joint's sampled loop.

    Lemma 1: ``Q = [[K_lD, -I/2], [-I/2, Lambda_t K_tD Lambda_t]] > 0`` (eq. (24)).
    Sampled: each joint's loop (link of effective inertia along the constraint at
    ``configurations`` with its URDF friction, spring, rotor, the laws (17) and (20), the
    differencing of ``tau_sd``) under the zero-order hold of ``period`` [s]
    (:func:`~flexjoint.controllers.tuning.loops.joint_loops`, docs/gain_design.md).

    Parameters
    ----------
    system
        The controller's :class:`~flexjoint.system.constrained_robot.ConstrainedRobot` (None: Lemma
        1 only).
    period
        Control period [s] (needed with ``system``).
    configurations
        Configurations (N, n) [rad] for the inertia (default: the system's neutral one
        projected onto the constraint).
    derivatives
        ``"difference"`` or ``"model"``: how the controller gets ``tau_sd'``, ``tau_sd''``.
    flexible
        (n,) bool, False for a rigid joint (default: the system's robot's, else all True):
        no torque loop, Lemma 1 margin ``inf``, the sampled motion loop alone.
    """
    if motion.K_lD.shape != torque.K_tD.shape:
        raise GainError(
            f"K_lD has {motion.K_lD.size} entries but K_tD has {torque.K_tD.size}; "
            "use one per joint"
        )
    n = motion.K_lD.size
    if flexible is None:
        flexible = np.ones(n, bool) if system is None else system.robot.flexible
    flex = np.asarray(flexible, dtype=bool)
    Q22 = torque.Lambda_t**2 * torque.K_tD
    c = np.diag(np.where(flex, -0.5, 0.0))  # a rigid joint has no torque error term
    Q = np.block([[np.diag(motion.K_lD), c], [c, np.diag(Q22)]])
    margins = np.where(flex, Q22 - 0.25 / motion.K_lD, np.inf)
    q_min = float(np.linalg.eigvalsh(Q)[0])
    if system is None:
        return GainCheck(margins, q_min)
    if period is None or not (np.isfinite(period) and period > 0):
        raise GainError(f"the sampled check needs a period > 0 [s], got {period!r}")
    period = float(period)
    Qs = system.project(system.robot.neutral()) if configurations is None else configurations
    a = effective_inertia(system, Qs)
    r = system.robot
    drives = (r.rotor_inertia, r.rotor_damping, r.joint_stiffness)  # inf: a rigid joint
    lam_l = np.full(n, float(np.max(motion.Lambda_l)))
    lam_l[system.independent] = motion.Lambda_l
    gains = [motion.K_lD, lam_l, torque.K_tD, torque.Lambda_t]
    fl = link_friction_slopes(r)  # the URDF link friction, in the plant and the model
    loops = joint_loops(drives, a, tuple(gains), period, derivatives, fl)  # type: ignore[arg-type]
    radii = loops.joint  # the whole joint loop (the stages alone only name the culprit)
    limits = []
    for j in np.flatnonzero(radii >= 1.0):
        limits.append(limiting_gain(drives, a, gains, int(j), period, derivatives, fl))
    named = tuple((r.joint_names[j], g, v, b) for j, g, v, b in limits)
    return GainCheck(margins, q_min, radii, float(period), named)


__all__ = [
    "GAIN_KEYS",
    "GainCheck",
    "Gains",
    "MotionGains",
    "TorqueGains",
    "check_gains",
    "diagonal",
    "frozen_vector",
]
