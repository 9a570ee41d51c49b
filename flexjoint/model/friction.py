"""Smooth joint friction: viscous, Coulomb and Stribeck torques as functions of a velocity.

Two places use them (docs/friction.md):

* **motor side** (per drive, :class:`Friction` held by
  :class:`~flexjoint.model.drives.JointDrive`): ``tau_fm(v) = (F_c + (F_s - F_c)
  exp(-(v / v_s)^2)) tanh(v / w)`` acts on the rotor equation
  ``I_m q_m'' + B_m q_m' + tau_fm(q_m') + tau_s = u``; the controllers are not told
  about it (an unmodelled disturbance).
* **link side** (from the URDF's ``<dynamics damping friction>``, which Pinocchio
  reads into ``model.damping`` and ``model.friction``): ``tau_fl(q') = d q' + f_c
  tanh(q' / w_l)`` acts on the link equation ``D q'' + C q' + G + tau_fl = tau_s +
  J_c^T lambda``; the controller's model knows it.

The functions take the velocity, so a joint without a rotor state (a rigid
joint) can use them on its link velocity. Every function returns the torque that
*opposes* the motion: the dynamics subtract it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from flexjoint.exceptions import DriveError

#: Default width w of the motor-side tanh [rad/s] (link side of the gear).
MOTOR_WIDTH = 0.01
#: Default Stribeck velocity v_s [rad/s].
STRIBECK_VELOCITY = 0.1
#: Default width w_l of the link-side (URDF) Coulomb tanh [rad/s]: wide enough that RK4 at
#: 1e-4 s stays stable on light wrist links ((d + f_c / w_l) / D below 2.8e4 1/s; xarm7's
#: joint7 reaches that limit at w_l = 0.5, docs/friction.md).
LINK_WIDTH = 1.0


def _positive(value: object, name: str, strict: bool, where: str) -> float:
    """``value`` as a finite float (> 0 if ``strict`` else >= 0), or a :class:`DriveError`."""
    try:
        if isinstance(value, (bool, str)):
            raise TypeError(name)
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise DriveError(f"{where} {name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and (v > 0 if strict else v >= 0)):
        bound = "> 0" if strict else ">= 0"
        raise DriveError(
            f"{where} {name} must be finite and {bound}, got {value!r}; friction torques "
            "oppose the motion, so give their magnitude"
        )
    return v


def stribeck_torque(
    v: np.ndarray | float,
    coulomb: np.ndarray | float,
    static: np.ndarray | float,
    stribeck_velocity: np.ndarray | float,
    width: np.ndarray | float,
) -> np.ndarray:
    """Smoothed Coulomb + Stribeck friction ``(F_c + (F_s - F_c) e^{-(v/v_s)^2}) tanh(v/w)``.

    Parameters
    ----------
    v
        Velocity (n,) [rad/s] (or [m/s] for a prismatic joint).
    coulomb, static
        Coulomb level F_c and static (breakaway) level F_s >= F_c [N m].
    stribeck_velocity
        Stribeck velocity v_s > 0 [rad/s].
    width
        Smoothing width w > 0 [rad/s]: ``tanh(v/w)`` replaces ``sign(v)``.

    Returns
    -------
    np.ndarray
        Friction torque (n,) [N m], odd in ``v``, that opposes the motion.
    """
    v = np.asarray(v, dtype=float)
    peak = np.asarray(static) - np.asarray(coulomb)
    return (coulomb + peak * np.exp(-((v / stribeck_velocity) ** 2))) * np.tanh(v / width)


def link_friction_torque(
    v: np.ndarray, damping: np.ndarray, coulomb: np.ndarray, width: float = LINK_WIDTH
) -> np.ndarray:
    """Link-side friction ``tau_fl = d q' + f_c tanh(q'/w_l)`` (n,) [N m].

    Parameters
    ----------
    v
        Link velocity q' (n,) [rad/s].
    damping
        Viscous coefficients d (n,) [N m s/rad] (``model.damping``).
    coulomb
        Coulomb levels f_c (n,) [N m] (``model.friction``).
    width
        Smoothing width w_l > 0 [rad/s].
    """
    return damping * v + coulomb * np.tanh(v / width)


@dataclass(frozen=True)
class Friction:
    """Motor-side Coulomb + Stribeck friction of one drive (link-side values).

    ``tau_fm(v) = (F_c + (F_s - F_c) exp(-(v / v_s)^2)) tanh(v / w)``; the viscous
    part is the drive's ``damping`` B_m. The default is no friction.

    Attributes
    ----------
    coulomb
        Coulomb level F_c [N m], >= 0.
    static
        Static (breakaway) level F_s [N m], >= F_c; None means F_c (no Stribeck peak).
    stribeck_velocity
        Stribeck velocity v_s [rad/s], > 0.
    width
        Smoothing width w [rad/s], > 0.
    """

    coulomb: float = 0.0
    static: float | None = None
    stribeck_velocity: float = STRIBECK_VELOCITY
    width: float = MOTOR_WIDTH

    def __post_init__(self) -> None:
        where = "friction"
        c = _positive(self.coulomb, "coulomb", False, where)
        s = c if self.static is None else _positive(self.static, "static", False, where)
        if s < c:
            raise DriveError(
                f"friction static level {self.static!r} N m is below the Coulomb level {c!r} "
                "N m; the breakaway torque F_s must be >= F_c (or leave static=None)"
            )
        object.__setattr__(self, "coulomb", c)
        object.__setattr__(self, "static", s)
        for name in ("stribeck_velocity", "width"):
            object.__setattr__(self, name, _positive(getattr(self, name), name, True, where))

    @property
    def is_zero(self) -> bool:
        """True when the friction torque is zero at every velocity."""
        return self.coulomb == 0.0 and self.static == 0.0

    def torque(self, v: np.ndarray | float) -> np.ndarray:
        """``tau_fm(v)`` [N m] at velocity ``v`` [rad/s] (any shape): :func:`stribeck_torque`."""
        assert self.static is not None  # set in __post_init__
        return stribeck_torque(v, self.coulomb, self.static, self.stribeck_velocity, self.width)

    def to_dict(self) -> dict[str, float]:
        """The sidecar table ``[joints.NAME.friction]`` of this friction."""
        return {k: float(v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: object, where: str = "friction") -> Friction:
        """Build from a sidecar table (keys: coulomb, static, stribeck_velocity, width)."""
        if not isinstance(data, Mapping):
            raise DriveError(f"{where} must be a table (coulomb, static, ...), got {data!r}")
        known = {"coulomb", "static", "stribeck_velocity", "width"}
        extra = set(data) - known
        if extra:
            raise DriveError(
                f"{where} has unknown keys {sorted(extra)}; allowed are {sorted(known)}"
            )
        try:
            return cls(**{str(k): v for k, v in data.items()})
        except DriveError as exc:
            raise DriveError(f"{where}: {exc}") from None


def setup_friction(
    robot: Any, urdf_friction: object, width: object
) -> tuple[float, np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
    """A robot's checked friction: ``(w_l, d, f_c, (F_c, F_s, v_s, w))``.

    ``d``, ``f_c`` (n,) come from ``model.damping``, ``model.friction`` (zeroed in the
    robot's own model copy if not ``urdf_friction``); the motor arrays from its drives.
    """
    if not isinstance(urdf_friction, bool):
        raise DriveError(f"urdf_friction must be True or False, got {urdf_friction!r}")
    w = _positive(width, "width", True, "link friction")
    model = robot.model
    if not urdf_friction:
        model.damping[:] = 0.0
        model.friction[:] = 0.0
    d, f = np.array(model.damping, dtype=float), np.array(model.friction, dtype=float)
    for name, values in (("damping", d), ("friction", f)):
        bad = [i for i, x in enumerate(values) if not (math.isfinite(x) and x >= 0)]
        if bad:
            joint = robot.joint_names[bad[0]]
            raise DriveError(
                f"joint {joint!r} has <dynamics {name}={values[bad[0]]!r}> in its URDF; it "
                "must be finite and >= 0: fix the URDF or load with urdf_friction=False"
            )
    return w, d, f, friction_arrays(robot.drives.frictions(robot.joint_names))


def friction_arrays(
    frictions: Sequence[Friction],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(F_c, F_s, v_s, w)`` as (n,) arrays, one entry per drive, for the plant kernels."""
    fr = list(frictions)
    return (
        np.array([f.coulomb for f in fr], dtype=float),
        np.array([f.static for f in fr], dtype=float),
        np.array([f.stribeck_velocity for f in fr], dtype=float),
        np.array([f.width for f in fr], dtype=float),
    )


__all__ = [
    "LINK_WIDTH",
    "MOTOR_WIDTH",
    "STRIBECK_VELOCITY",
    "Friction",
    "friction_arrays",
    "setup_friction",
    "link_friction_torque",
    "stribeck_torque",
]
