"""One joint's table of a drive sidecar file (TOML) as a :class:`~flexjoint.model.JointDrive`.

:meth:`flexjoint.model.drives.Drives.from_dict` reads each ``[joints.NAME]`` table with
:func:`entry_drive`: link-side ``inertia``, ``damping`` or motor-side
``motor_inertia``, ``motor_damping``, ``gear_ratio``; and ``stiffness`` or, for a
rigid joint (docs/rigid_joints.md), ``rigid = true``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from flexjoint.exceptions import DriveError
from flexjoint.model.drive_options import EXTRA_KEYS, with_extras

#: The keys a joint's table may have.
KNOWN_KEYS = frozenset(
    {
        "inertia",
        "damping",
        "stiffness",
        "motor_inertia",
        "motor_damping",
        "gear_ratio",
        "rigid",
    }
)


def entry_drive(
    name: object,
    entry: object,
    where: str,
    formula: str,
    gear_ratios: Mapping[str, float | str],
    drive_type: Any,
) -> Any:
    """The drive of joint ``name`` from its sidecar table ``entry``.

    ``where`` names the file in messages; ``gear_ratios`` gives default gear ratios by
    joint (a URDF's ``<transmission>``); ``drive_type`` is
    :class:`~flexjoint.model.drives.JointDrive` (passed in: this module does not import
    drives.py, which imports it). Raises a :class:`DriveError` naming the key.
    """
    known = KNOWN_KEYS | set(EXTRA_KEYS)
    if not isinstance(entry, Mapping):
        raise DriveError(f"{where}: joints.{name} must be a table")
    extra = set(entry) - known
    if extra:
        raise DriveError(
            f"{where}: joints.{name} has unknown keys {sorted(extra)}; allowed are {sorted(known)}"
        )
    rigid = entry.get("rigid", False)
    if not isinstance(rigid, bool):
        raise DriveError(f"{where}: joints.{name}.rigid must be true or false, got {rigid!r}")
    if rigid and "stiffness" in entry:
        raise DriveError(
            f"{where}: joints.{name} has rigid = true and a stiffness; a rigid joint has "
            "no spring: remove one of them"
        )
    if not rigid and "stiffness" not in entry:
        raise DriveError(f"{where}: joints.{name} needs a stiffness [N m/rad] (or rigid = true)")
    stiffness = None if rigid else _number(entry, "stiffness", where, name)
    if "gear_ratio" in entry and "motor_inertia" not in entry:
        raise DriveError(f"{where}: joints.{name} has gear_ratio but no motor_inertia")
    try:
        if "motor_inertia" in entry:
            ratio = entry.get("gear_ratio", gear_ratios.get(str(name)))
            if ratio is None:
                raise DriveError(
                    f"{where}: joints.{name} has motor_inertia but no gear_ratio, and the "
                    "URDF has no <transmission> reduction for it; add gear_ratio"
                )
            origin = "" if "gear_ratio" in entry else " (the URDF's <transmission>)"
            ratio = _number({"gear_ratio": ratio}, "gear_ratio", where + origin, name)
            if not ratio > 0:
                raise DriveError(
                    f"{where}: joints.{name}.gear_ratio{origin} is {ratio!r}; a gear "
                    "ratio must be > 0 (a reversed direction belongs in the joint axis)"
                )
            drive = drive_type.from_motor(
                motor_inertia=_number(entry, "motor_inertia", where, name),
                gear_ratio=ratio,
                stiffness=stiffness,
                motor_damping=_number(entry, "motor_damping", where, name, 0.0),
                formula=formula,
            )
        else:
            if "inertia" not in entry:
                raise DriveError(
                    f"{where}: joints.{name} needs inertia (link side) or "
                    "motor_inertia with gear_ratio"
                )
            drive = drive_type(
                _number(entry, "inertia", where, name),
                _number(entry, "damping", where, name, 0.0),
                stiffness,
            )
        ratio = entry.get("gear_ratio", gear_ratios.get(str(name)))
        drive = with_extras(drive, entry, f"{where}: joints.{name}", ratio)
    except DriveError as exc:
        if str(exc).startswith(where):
            raise
        raise DriveError(f"{where}: joints.{name}: {exc}") from None
    return drive


def _number(
    entry: Mapping[str, object], key: str, where: str, joint: object, default: float | None = None
) -> float:
    """``entry[key]`` as a float, or a :class:`DriveError` naming the value."""
    value = entry.get(key, default)
    try:
        if isinstance(value, (bool, str)):
            raise TypeError(key)
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise DriveError(
            f"{where}: joints.{joint}.{key} must be a number, got {value!r}; write e.g. {key} = 1.5"
        ) from None
    if not math.isfinite(number):
        raise DriveError(
            f"{where}: joints.{joint}.{key} must be finite, got {value!r}; give a physical value"
        )
    return number


__all__ = ["KNOWN_KEYS", "entry_drive"]
