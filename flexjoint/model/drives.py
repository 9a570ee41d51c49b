"""Joint drives: rotor inertia, rotor damping and joint spring of each joint.

A drive turns a rigid URDF joint into the flexible joint of the paper's
eqs. (2)-(3): ``I_m q_m'' + B_m q_m' + tau_s = u`` and ``tau_s = K_s (q_m - q_l)``.
All values are **link side**: ``q_m`` is the rotor angle divided by the gear
ratio. URDF has no field for them, so they live in a TOML *sidecar* file beside
the URDF (``robot.drives.toml``) or are given in code.

A drive without a spring (``stiffness=None``, :meth:`JointDrive.rigid_drive`)
makes a **rigid joint**: its rotor moves with the link, so its inertia and
damping act on the joint directly (docs/rigid_joints.md).
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np

from flexjoint.exceptions import DriveError
from flexjoint.files import write_text
from flexjoint.model.drive_options import check_extras, extra_lines
from flexjoint.model.drive_sidecar import entry_drive
from flexjoint.model.friction import Friction

ReflectionFormula = Literal["gamma^2", "paper"]
FORMULAS: tuple[str, ...] = ("gamma^2", "paper")


def reflect(value: float, gear_ratio: float, formula: str = "gamma^2") -> float:
    """Reflect a motor-side inertia or damping to the link side.

    Parameters
    ----------
    value
        Motor-side rotor inertia J_m [kg m^2] or damping b_m [N m s/rad].
    gear_ratio
        Gear ratio gamma [-], > 0.
    formula
        ``"gamma^2"`` gives ``gamma^2 value`` (the common formula);
        ``"paper"`` gives ``gamma (gamma + 1) value`` (the paper's harmonic drive).

    Returns
    -------
    float
        Link-side value [kg m^2] or [N m s/rad].
    """
    if not (math.isfinite(gear_ratio) and gear_ratio > 0):
        raise DriveError(f"gear ratio must be a finite number > 0, got {gear_ratio!r}")
    if formula == "gamma^2":
        return gear_ratio**2 * value
    if formula == "paper":
        return gear_ratio * (gear_ratio + 1.0) * value
    raise DriveError(f"unknown reflected-inertia formula {formula!r}; use one of {FORMULAS}")


@dataclass(frozen=True)
class JointDrive:
    """Link-side drive parameters of one joint.

    Attributes
    ----------
    inertia
        Rotor inertia I_m seen from the link side [kg m^2], > 0.
    damping
        Rotor viscous damping B_m seen from the link side [N m s/rad], >= 0.
    stiffness
        Joint spring stiffness K_s [N m/rad], > 0; ``None`` for a rigid joint (no
        spring: the rotor moves with the link, see docs/rigid_joints.md).
    friction
        Motor-side Coulomb + Stribeck friction (:class:`~flexjoint.model.friction.Friction`,
        link-side values; default none). Not known to the controllers.
    torque_limit
        Largest ``|u|`` the motor can apply, link side [N m], > 0; None: no limit.
    """

    inertia: float
    damping: float
    stiffness: float | None
    friction: Friction = field(default_factory=Friction)
    torque_limit: float | None = None

    def __post_init__(self) -> None:
        checks: list[tuple[str, object, bool]] = [
            ("inertia", self.inertia, True),
            ("damping", self.damping, False),
        ]
        if self.stiffness is not None:
            checks.append(("stiffness", self.stiffness, True))
        for name, value, strict in checks:
            try:
                if isinstance(value, (bool, str)):
                    raise TypeError(name)
                v = float(value)  # type: ignore[arg-type]
            except (TypeError, ValueError):
                raise DriveError(
                    f"drive {name} must be a number, got {value!r}; e.g. {name}=1.5"
                ) from None
            ok = math.isfinite(v) and (v > 0 if strict else v >= 0)
            if not ok:
                bound = "> 0" if strict else ">= 0"
                raise DriveError(
                    f"drive {name} must be finite and {bound}, got {value!r}; "
                    f"give a physical {name}"
                    + (" (stiffness=None makes a rigid joint)" if name == "stiffness" else "")
                )
            object.__setattr__(self, name, v)
        check_extras(self)

    @property
    def rigid(self) -> bool:
        """Whether the drive has no spring (a rigid joint)."""
        return self.stiffness is None

    @classmethod
    def rigid_drive(cls, inertia: float, damping: float = 0.0) -> JointDrive:
        """A drive without a spring: rotor inertia [kg m^2] and damping [N m s/rad] on the joint."""
        return cls(inertia, damping, None)

    def as_rigid(self) -> JointDrive:
        """The same rotor without its spring (same inertia and damping)."""
        return replace(self, stiffness=None)

    @classmethod
    def from_motor(
        cls,
        motor_inertia: float,
        gear_ratio: float,
        stiffness: float | None,
        motor_damping: float = 0.0,
        formula: str = "gamma^2",
    ) -> JointDrive:
        """Build a drive from motor-side values and a gear ratio.

        Parameters
        ----------
        motor_inertia
            Rotor (and gear) inertia J_m [kg m^2] on the motor side.
        gear_ratio
            gamma [-].
        stiffness
            Joint stiffness K_s [N m/rad]; ``None`` for a rigid joint.
        motor_damping
            Rotor damping b_m [N m s/rad] on the motor side.
        formula
            Reflection formula, see :func:`reflect`.
        """
        return cls(
            inertia=reflect(motor_inertia, gear_ratio, formula),
            damping=reflect(motor_damping, gear_ratio, formula),
            stiffness=stiffness,
        )

    def scaled(
        self, inertia: float = 1.0, damping: float = 1.0, stiffness: float = 1.0
    ) -> JointDrive:
        """Return a copy with each parameter multiplied by a factor (e.g. a wrong model).

        A rigid drive stays rigid (the stiffness factor does not apply to it).
        """
        for name, factor in (("inertia", inertia), ("damping", damping), ("stiffness", stiffness)):
            if isinstance(factor, bool) or not isinstance(factor, (int, float)):
                raise DriveError(f"the {name} factor must be a number, got {factor!r}")
        k = None if self.stiffness is None else self.stiffness * stiffness
        return replace(
            self, inertia=self.inertia * inertia, damping=self.damping * damping, stiffness=k
        )


@dataclass(frozen=True)
class Drives:
    """The drives of a robot, by joint name (immutable).

    Attributes
    ----------
    joints
        Pairs ``(joint_name, JointDrive)``; build from a mapping with :meth:`of`.
    """

    joints: tuple[tuple[str, JointDrive], ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        names = [n for n, _ in self.joints]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise DriveError(f"drives given twice for joints {dup}; give one drive per joint")
        for name, drive in self.joints:
            if not isinstance(drive, JointDrive):
                raise DriveError(f"drive of joint {name!r} must be a JointDrive, got {drive!r}")

    @classmethod
    def of(cls, mapping: Mapping[str, JointDrive]) -> Drives:
        """Build from a ``{joint_name: JointDrive}`` mapping."""
        if not isinstance(mapping, Mapping):
            raise DriveError(
                f"drives must be a {{joint name: JointDrive}} mapping, got {mapping!r}"
            )
        return cls(tuple(mapping.items()))

    @classmethod
    def uniform(cls, joint_names: Iterable[str], drive: JointDrive) -> Drives:
        """The same drive on every named joint."""
        return cls(tuple((n, drive) for n in joint_names))

    def as_dict(self) -> dict[str, JointDrive]:
        """A ``{joint_name: JointDrive}`` copy."""
        return dict(self.joints)

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names that have a drive."""
        return tuple(n for n, _ in self.joints)

    def __getitem__(self, name: str) -> JointDrive:
        for n, d in self.joints:
            if n == name:
                return d
        raise DriveError(f"no drive for joint {name!r}; drives exist for {list(self.names)}")

    def __contains__(self, name: object) -> bool:
        return any(n == name for n, _ in self.joints)

    def arrays(self, joint_names: Iterable[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Link-side ``(I_m, B_m, K_s)`` as (n,) arrays in the order of ``joint_names``.

        Every named joint must be flexible (a rigid joint has no K_s): use
        :meth:`flexible` and :meth:`stiffness` for a mix.
        """
        names = list(joint_names)
        rigid = [n for n in names if self[n].rigid]
        if rigid:
            raise DriveError(
                f"joints {rigid} are rigid (no spring stiffness); use Drives.flexible(...) and "
                "Drives.stiffness(...) for a robot with rigid joints"
            )
        ds = [self[n] for n in names]
        return (
            np.array([d.inertia for d in ds]),
            np.array([d.damping for d in ds]),
            np.array([float(d.stiffness) for d in ds]),  # type: ignore[arg-type]
        )

    def torque_limits(self, joint_names: Iterable[str]) -> np.ndarray:
        """Link-side torque limits (n,) [N m] in the order of ``joint_names`` (inf: none)."""
        ds = [self[n] for n in joint_names]
        return np.array([np.inf if d.torque_limit is None else d.torque_limit for d in ds])

    def frictions(self, joint_names: Iterable[str]) -> tuple[Friction, ...]:
        """Motor-side frictions in the order of ``joint_names``."""
        return tuple(self[n].friction for n in joint_names)

    def flexible(self, joint_names: Iterable[str]) -> np.ndarray:
        """(n,) bool: whether each named joint has a spring (True) or is rigid (False)."""
        return np.array([not self[n].rigid for n in joint_names], dtype=bool)

    def stiffness(self, joint_names: Iterable[str]) -> np.ndarray:
        """K_s (n_f,) [N m/rad] of the flexible joints among ``joint_names``, in that order."""
        ds = [self[n] for n in joint_names]
        return np.array([float(d.stiffness) for d in ds if d.stiffness is not None])

    @property
    def rigid_names(self) -> tuple[str, ...]:
        """Names of the rigid joints (drives without a spring)."""
        return tuple(n for n, d in self.joints if d.rigid)

    def with_rigid(self, names: Iterable[str]) -> Drives:
        """A copy in which the named joints are rigid (their inertia and damping kept).

        Raises
        ------
        DriveError
            A name has no drive (the message lists the joints), or ``names`` is a
            single string (give a list of names).
        """
        if isinstance(names, str):
            raise DriveError(
                f"with_rigid needs a list of joint names, got the string {names!r}; "
                f"write with_rigid([{names!r}])"
            )
        wanted = list(names)
        unknown = [n for n in wanted if n not in self]
        if unknown:
            raise DriveError(
                f"cannot make joints {unknown} rigid: they have no drive; the joints are "
                f"{list(self.names)}"
            )
        chosen = set(wanted)
        return Drives(tuple((n, d.as_rigid() if n in chosen else d) for n, d in self.joints))

    def scaled(self, inertia: float = 1.0, damping: float = 1.0, stiffness: float = 1.0) -> Drives:
        """Every drive scaled, see :meth:`JointDrive.scaled`."""
        return Drives(tuple((n, d.scaled(inertia, damping, stiffness)) for n, d in self.joints))

    def with_drive(self, name: str, drive: JointDrive) -> Drives:
        """A copy with one joint's drive set or replaced."""
        items = dict(self.joints)
        items[name] = drive
        return replace(self, joints=tuple(items.items()))

    # ------------------------------------------------------------------ I/O
    @classmethod
    def load(cls, path: str | Path, gear_ratios: Mapping[str, float | str] | None = None) -> Drives:
        """Read a drive sidecar file (TOML).

        The file has an optional top-level ``formula`` (``"gamma^2"`` or ``"paper"``)
        and one table ``[joints.NAME]`` per joint with either ``inertia``,
        ``damping`` (link side) or ``motor_inertia``, ``motor_damping``,
        ``gear_ratio`` (motor side), and ``stiffness`` -- or, for a rigid joint,
        ``rigid = true`` and no ``stiffness``.
        """
        if not isinstance(path, (str, Path)) or str(path) == "":
            raise DriveError(f"Drives.load needs the sidecar file's path, got {path!r}")
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise DriveError(f"drive sidecar file {str(path)!r} does not exist") from None
        except (OSError, UnicodeError) as exc:
            raise DriveError(f"drive sidecar file {str(path)!r} cannot be read: {exc}") from None
        except tomllib.TOMLDecodeError as exc:
            raise DriveError(f"drive sidecar file {str(path)!r} is not valid TOML: {exc}") from None
        return cls.from_dict(data, where=str(path), gear_ratios=gear_ratios)

    @classmethod
    def from_dict(
        cls,
        data: Mapping[str, object],
        where: str = "drive table",
        gear_ratios: Mapping[str, float | str] | None = None,
    ) -> Drives:
        """Build from the parsed sidecar structure (see :meth:`load`).

        ``gear_ratios`` gives default gear ratios by joint (e.g. from a URDF's
        ``<transmission>`` elements) for entries with ``motor_inertia`` but no
        ``gear_ratio``.
        """
        gear_ratios = dict(gear_ratios or {})
        formula = data.get("formula", "gamma^2")
        if formula not in FORMULAS:
            raise DriveError(f"{where}: unknown formula {formula!r}; use one of {FORMULAS}")
        formula = str(formula)
        joints = data.get("joints")
        if not isinstance(joints, Mapping) or not joints:
            raise DriveError(f"{where}: needs a [joints.NAME] table for each joint")
        out = []
        for name, entry in joints.items():
            drive = entry_drive(name, entry, where, formula, gear_ratios, JointDrive)
            out.append((str(name), drive))
        return cls(tuple(out))

    def save(self, path: str | Path) -> None:
        """Write a sidecar file with link-side values (readable by :meth:`load`), atomically."""
        lines = ["# flexjoint drive sidecar: link-side values", ""]
        for name, d in self.joints:
            lines += [
                f"[joints.{json.dumps(name)}]",  # a TOML basic string
                f"inertia = {d.inertia!r}",
                f"damping = {d.damping!r}",
                "rigid = true" if d.stiffness is None else f"stiffness = {d.stiffness!r}",
                *extra_lines(name, d),
                "",
            ]
        write_text(path, "\n".join(lines))


__all__ = ["Drives", "JointDrive", "reflect"]
