"""Motor torque limits: which limits a robot has, the torque the plant applies, the counts.

A drive's ``torque_limit`` [N m] (link side, :class:`~flexjoint.model.drives.JointDrive`)
bounds the input: the plant applies ``u_applied = clip(u, -u_max, u_max)``
(:func:`applied_torque`, mirrored by the plant kernel). :func:`flexjoint.simulate`
logs ``u_applied`` beside the commanded ``u`` and records per joint how many ticks
and how long it saturated (metadata ``saturation``, :func:`saturation_summary`);
a start whose gravity torque exceeds a limit is refused (:func:`check_start_limits`).
Limits are opt-in (docs/friction.md): None unless the sidecar or the user gives them,
``robot.with_torque_limits("urdf")`` takes the URDF's ``<limit effort>``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Union

import numpy as np

from flexjoint.exceptions import DriveError
from flexjoint.model.drive_options import check_torque_limit
from flexjoint.model.errors import TorqueLimitError

#: What :meth:`FlexibleJointRobot.with_torque_limits` accepts.
TorqueLimits = Union[  # noqa: UP007
    str, float, Sequence[Union[float, None]], Mapping[str, Union[float, None]], None  # noqa: UP007
]


def limited_drives(robot: Any, limits: TorqueLimits) -> Any:
    """The robot's :class:`~flexjoint.model.drives.Drives` with the given torque limits.

    Parameters
    ----------
    robot
        A :class:`~flexjoint.model.robot.FlexibleJointRobot`.
    limits
        ``"urdf"``: each joint's URDF ``<limit effort>`` [N m], which URDF defines
        at the joint (link side of any gear; a missing or zero effort means no limit);
        a number [N m] for every joint; a sequence of one number (or None) per joint,
        in joint order; a ``{joint: N m or None}`` mapping (other joints keep theirs);
        None: no limit on any joint.
    """
    from dataclasses import replace

    names = robot.joint_names
    drives = robot.drives
    if isinstance(limits, str):
        if limits != "urdf":
            raise DriveError(
                f"torque limits {limits!r}: use 'urdf', a number [N m], a {{joint: N m}} "
                "mapping or None"
            )
        effort = np.asarray(robot.model.effortLimit, dtype=float)
        values: dict[str, float | None] = {
            n: (float(e) if math.isfinite(e) and e > 0 else None)
            for n, e in zip(names, effort, strict=True)
        }
    elif limits is None:
        values = dict.fromkeys(names)
    elif isinstance(limits, Mapping):
        unknown = [k for k in limits if k not in names]
        if unknown:
            raise DriveError(
                f"torque limits given for joints {unknown} that the robot does not have; its "
                f"joints are {list(names)}"
            )
        values = dict(limits)
    elif isinstance(limits, (Sequence, np.ndarray)) and not isinstance(limits, (str, bytes)):
        given = list(limits)
        if len(given) != len(names):
            raise DriveError(
                f"torque limits {given} give {len(given)} values for {len(names)} joints "
                f"{list(names)}: give one per joint (None for no limit), or a mapping"
            )
        values = dict(zip(names, given, strict=True))
    else:
        value = check_torque_limit(limits, "the")
        values = dict.fromkeys(names, value)
    for name, value in values.items():
        drives = drives.with_drive(
            name, replace(drives[name], torque_limit=check_torque_limit(value, f"joint {name!r}"))
        )
    return drives


def applied_torque(u: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """The torque the motors apply: ``clip(u, -limit, limit)`` (n,) [N m] (inf: no limit)."""
    return np.minimum(np.maximum(u, -limit), limit)  # np.clip, at half its cost on (n,)


def saturated_ticks(u: np.ndarray, u_applied: np.ndarray) -> np.ndarray:
    """(ticks, n) booleans: where the applied torque differs from the commanded one."""
    return np.asarray(u) != np.asarray(u_applied)


def saturation_summary(
    u: np.ndarray, u_applied: np.ndarray, period: float, joint_names: Sequence[str]
) -> dict[str, Any]:
    """Per joint: ticks saturated and their time [s] (each tick holds u for one period).

    Returns ``{"ticks": [...], "seconds": [...], "joints": [...]}`` (run-log metadata
    ``saturation``).
    """
    sat = saturated_ticks(u, u_applied)
    ticks = sat.sum(axis=0).astype(int) if sat.size else np.zeros(len(joint_names), int)
    return {
        "joints": list(joint_names),
        "ticks": [int(k) for k in ticks],
        "seconds": [float(k * period) for k in ticks],
    }


def losses_metadata(robot: Any) -> dict[str, Any]:
    """Run-log metadata of a robot's friction and torque limits (None: no limit)."""
    Fc, Fs, vs, w = robot.motor_friction_arrays
    return {
        "torque_limits": [None if not math.isfinite(x) else float(x) for x in robot.torque_limit],
        "friction": {
            "link_damping": robot.link_damping.tolist(),
            "link_coulomb": robot.link_coulomb.tolist(),
            "link_width": float(robot.link_friction_width),
            "motor_coulomb": Fc.tolist(),
            "motor_static": Fs.tolist(),
            "motor_stribeck_velocity": vs.tolist(),
            "motor_width": w.tolist(),
        },
    }


def check_start_limits(robot: Any, q0: np.ndarray) -> None:
    """Refuse a start whose gravity torque ``G(q0)`` exceeds a joint's torque limit.

    Raises
    ------
    TorqueLimitError
        Naming the joint, its gravity torque and its limit.
    """
    limit = robot.torque_limit
    if not np.any(np.isfinite(limit)):
        return
    G = robot.gravity(q0)
    over = np.abs(G) > limit
    if np.any(over):
        j = int(np.argmax(over))
        raise TorqueLimitError(
            f"joint {robot.joint_names[j]!r} must hold a gravity torque of {G[j]:.4g} N m at "
            f"the start, above its torque limit {limit[j]:g} N m; raise its torque_limit or "
            "start where gravity needs less"
        )


__all__ = [
    "TorqueLimits",
    "applied_torque",
    "check_start_limits",
    "limited_drives",
    "losses_metadata",
    "saturated_ticks",
    "saturation_summary",
]
