"""The optional fields of a drive: motor friction and torque limit (checks and sidecar I/O).

A :class:`~flexjoint.model.drives.JointDrive` carries, beside ``I_m``, ``B_m`` and ``K_s``,
a motor-side :class:`~flexjoint.model.friction.Friction` and a ``torque_limit`` [N m]
(link side, None: none). In the sidecar (``robot.drives.toml``) they are, per
joint (docs/friction.md)::

    [joints.shoulder]
    inertia = 0.05
    stiffness = 5000.0
    torque_limit = 80.0            # link side [N m]; or motor_torque_limit with gear_ratio
    [joints.shoulder.friction]
    coulomb = 0.5                  # F_c [N m], link side
    static = 0.8                   # F_s [N m] (default: coulomb)
    stribeck_velocity = 0.1        # v_s [rad/s]
    width = 0.01                   # w [rad/s] of tanh(v / w)

``motor_torque_limit`` is the motor's own limit [N m] on the motor side; the link
side sees ``gamma`` times it (the gear multiplies torque by its ratio, ideal gear).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from flexjoint.exceptions import DriveError
from flexjoint.model.friction import Friction

#: Sidecar keys of a joint's table handled here.
EXTRA_KEYS: tuple[str, ...] = ("friction", "torque_limit", "motor_torque_limit")


def check_torque_limit(value: object, where: str = "drive") -> float | None:
    """``value`` as a torque limit > 0 [N m] or None, or a :class:`DriveError` naming it."""
    if value is None:
        return None
    try:
        if isinstance(value, (bool, str)):
            raise TypeError(value)
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise DriveError(
            f"{where} torque_limit must be a number [N m] or None, got {value!r}"
        ) from None
    if not (v > 0 and not math.isnan(v)):
        raise DriveError(
            f"{where} torque_limit must be > 0 [N m] (None for no limit), got {value!r}; "
            "a motor that can apply no torque cannot hold the arm"
        )
    return None if math.isinf(v) else v


def check_extras(drive: Any) -> None:
    """Validate and normalise ``drive.friction`` and ``drive.torque_limit`` (in place, frozen)."""
    if not isinstance(drive.friction, Friction):
        raise DriveError(
            f"drive friction must be a flexjoint.model.friction.Friction, got {drive.friction!r}; "
            "e.g. friction=Friction(coulomb=0.5)"
        )
    object.__setattr__(drive, "torque_limit", check_torque_limit(drive.torque_limit))


def with_extras(drive: Any, entry: Mapping[str, object], where: str, gear_ratio: object) -> Any:
    """``drive`` with the friction and torque limit of a sidecar ``entry`` (see module doc)."""
    changes: dict[str, Any] = {}
    if "friction" in entry:
        changes["friction"] = Friction.from_dict(entry["friction"], f"{where}.friction")
    if "torque_limit" in entry and "motor_torque_limit" in entry:
        raise DriveError(f"{where} has torque_limit and motor_torque_limit; give one")
    if "torque_limit" in entry:
        changes["torque_limit"] = check_torque_limit(entry["torque_limit"], f"{where}:")
    if "motor_torque_limit" in entry:
        if gear_ratio is None:
            raise DriveError(
                f"{where} has motor_torque_limit but no gear_ratio (and the URDF has no "
                "<transmission> reduction for it); add gear_ratio or give torque_limit"
            )
        motor = check_torque_limit(entry["motor_torque_limit"], f"{where}: motor")
        try:
            ratio = float(gear_ratio)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise DriveError(
                f"{where} has motor_torque_limit and gear ratio {gear_ratio!r}, not a number; "
                "add gear_ratio = <number> to the table or give torque_limit"
            ) from None
        changes["torque_limit"] = None if motor is None else motor * ratio
    return replace(drive, **changes) if changes else drive


def extra_lines(name: str, drive: Any) -> list[str]:
    """Sidecar lines for a drive's torque limit and friction (none for the defaults)."""
    import json

    lines = []
    if drive.torque_limit is not None:
        lines.append(f"torque_limit = {drive.torque_limit!r}")
    if not drive.friction.is_zero or drive.friction != Friction():
        lines.append(f"[joints.{json.dumps(name)}.friction]")
        lines += [f"{k} = {v!r}" for k, v in drive.friction.to_dict().items()]
    return lines


__all__ = ["EXTRA_KEYS", "check_extras", "check_torque_limit", "extra_lines", "with_extras"]
