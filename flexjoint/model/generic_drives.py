"""Generic drives for an arm whose URDF has none, scaled to the arm where one set is wrong.

The rule (docs/your_own_arm.md, drives), the same for ``load_urdf``, ``load_example_robot``
and every CLI command:

1. Start from :func:`~flexjoint.model.robot.default_drive` on every joint: rotor inertia
   ``I_m = 0.05 kg m^2``, damping ``B_m = 0.5 N m s/rad``, spring ``K_s = 5000 N m/rad``
   (link side).
2. Keep every joint's spring mode below the Nyquist rate of the control period ``T``:
   the joint's spring, its rotor and the link inertia it moves (``M_ii``, the
   joint-space mass matrix's diagonal at the arm's neutral pose clipped into its
   limits) ring at ``omega_i = sqrt(K_s (1 / M_ii + 1 / I_m))`` [rad/s]; where that is
   above :data:`SPRING_FRACTION` of ``pi / T``, ``K_s`` is lowered to put it there:
   ``K_s = (SPRING_FRACTION pi / T)^2 / (1 / M_ii + 1 / I_m)``. A discrete controller
   cannot act on a mode above the Nyquist rate of its period; light wrist links on
   5000 N m/rad ring at kHz.

:func:`generic_drives` also reports each joint's largest static deflection under
gravity, ``max |g_i(q)| / K_s`` over the neutral pose and 16 poses spread over the
limits, so that a soft generic spring is seen. For scale: the IRIS arm's measured
springs are 8.5-10 N m/rad (paper, Table 1; urdf/iris.drives.toml); the default
``K_s`` sits between those and industrial harmonic-drive arms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import DriveError
from flexjoint.model.drives import Drives, JointDrive

#: The generic drive of step 1 (the values of :func:`flexjoint.model.robot.default_drive`).
GENERIC = JointDrive(inertia=0.05, damping=0.5, stiffness=5000.0)
#: Spring modes are kept at or below this fraction of the Nyquist rate ``pi / T``.
SPRING_FRACTION = 0.9
#: The control period the drives are scaled for unless told [s].
DEFAULT_PERIOD = 1e-3
#: Poses (besides the neutral one) where the gravity deflection is evaluated.
GRAVITY_POSES = 16


@dataclass(frozen=True)
class GenericDrive:
    """What the rule gave one joint.

    Attributes
    ----------
    joint
        The joint's name.
    drive
        The drive (link side).
    link_inertia
        ``M_ii`` at the reference pose [kg m^2].
    spring_hz
        The spring mode ``omega_i / (2 pi)`` with this drive [Hz].
    scaled
        Whether ``K_s`` was lowered below the generic 5000 N m/rad (step 2).
    deflection
        Largest static deflection under gravity, ``max |g_i| / K_s`` [rad].
    """

    joint: str
    drive: JointDrive
    link_inertia: float
    spring_hz: float
    scaled: bool
    deflection: float


def reference_pose(model: pin.Model) -> np.ndarray:
    """The neutral configuration clipped into the joint limits (nq,)."""
    q = pin.neutral(model)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    finite = np.isfinite(lo) & np.isfinite(hi) & (hi >= lo)
    q[finite] = np.clip(q[finite], lo[finite], hi[finite])
    return q


def _gravity_poses(model: pin.Model, q0: np.ndarray) -> list[np.ndarray]:
    lo = np.clip(np.nan_to_num(model.lowerPositionLimit, nan=-math.pi), -math.pi, math.pi)
    hi = np.clip(np.nan_to_num(model.upperPositionLimit, nan=math.pi), -math.pi, math.pi)
    hi = np.maximum(hi, lo)
    rng = np.random.default_rng(0)  # the same poses every time
    return [q0] + [lo + (hi - lo) * rng.random(model.nq) for _ in range(GRAVITY_POSES)]


def generic_drives(
    model: pin.Model, period: float = DEFAULT_PERIOD
) -> tuple[Drives, list[GenericDrive]]:
    """The generic drives of the rule (module docstring) for every joint of ``model``.

    Parameters
    ----------
    model
        The arm (after locking), one coordinate per joint.
    period
        The control period ``T`` [s] the spring modes must stay below the Nyquist rate of.

    Returns
    -------
    tuple
        The :class:`Drives` and one :class:`GenericDrive` per joint (what was chosen, why).
    """
    T = float(period) if isinstance(period, (int, float)) else math.nan
    if not (math.isfinite(T) and T > 0):
        raise DriveError(f"the control period must be finite and > 0 [s], got {period!r}")
    data = model.createData()
    q0 = reference_pose(model)
    M = np.diag(pin.crba(model, data, q0)).copy()
    gravity = np.max(
        [np.abs(pin.computeGeneralizedGravity(model, data, q)) for q in _gravity_poses(model, q0)],
        axis=0,
    )
    omega_max = SPRING_FRACTION * math.pi / T
    notes, joints = [], []
    for i, name in enumerate(model.names[1:]):
        if not M[i] > 0:
            raise DriveError(
                f"joint {str(name)!r} moves no inertia about its axis (M_ii = {M[i]:.3g} "
                "kg m^2 at the reference pose), so no spring keeps its mode below the Nyquist "
                "rate: give its links mass and inertia, lock the joint, or give drives for it"
            )
        compliance = 1.0 / M[i] + 1.0 / GENERIC.inertia
        assert GENERIC.stiffness is not None
        k = min(GENERIC.stiffness, omega_max**2 / compliance)
        drive = JointDrive(GENERIC.inertia, GENERIC.damping, k)
        notes.append(
            GenericDrive(
                joint=str(name),
                drive=drive,
                link_inertia=float(M[i]),
                spring_hz=math.sqrt(k * compliance) / (2 * math.pi),
                scaled=k < GENERIC.stiffness,
                deflection=float(gravity[i] / k),
            )
        )
        joints.append((str(name), drive))
    return Drives(tuple(joints)), notes


def describe(notes: list[GenericDrive], period: float = DEFAULT_PERIOD) -> str:
    """One line: the generic values, and which joints' springs were lowered to what."""
    g = GENERIC
    line = (
        f"generic on all {len(notes)} joints (I_m {g.inertia:g} kg m^2, B_m {g.damping:g} "
        f"N m s/rad, K_s {g.stiffness:g} N m/rad)"
    )
    scaled = [n for n in notes if n.scaled]
    if scaled:
        line += (
            f"; K_s lowered to keep spring modes <= {SPRING_FRACTION:g} x Nyquist of "
            f"{1e3 * period:g} ms ({SPRING_FRACTION / (2 * period):g} Hz) on "
            + ", ".join(f"{n.joint} {n.drive.stiffness:.3g}" for n in scaled)
        )
    worst = max(notes, key=lambda n: n.deflection)
    return line + f"; largest gravity deflection {worst.deflection:.2g} rad ({worst.joint})"


__all__ = [
    "DEFAULT_PERIOD",
    "GENERIC",
    "GRAVITY_POSES",
    "SPRING_FRACTION",
    "GenericDrive",
    "describe",
    "generic_drives",
    "reference_pose",
]
