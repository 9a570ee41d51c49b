"""What a loaded robot assumed: its drives and where they came from, its repaired inertias.

:func:`drives_record` is what :func:`~flexjoint.loop.simulation.simulate` writes to the run
log's metadata (``metadata["drives"]``): per joint the link-side rotor inertia
``I_m`` [kg m^2], damping ``B_m`` [N m s/rad], spring ``K_s`` [N m/rad] (None for a
rigid joint), the gear ratio where one is known (a drive table's ``gear_ratio``, else
the URDF's numeric ``<transmission>`` reduction) and the source of the values
(``"given"``, ``"table:PATH"``, ``"generic"``), the torque limit, the URDF's link
damping and friction in use and its effort limit. :func:`drive_lines` says it in one
line each. :func:`inertia_record` is ``metadata["inertia_repairs"]``: per link repaired
at load (``repair_inertia=True``) how far its inertia moved
(:class:`~flexjoint.model.inertia.InertiaRepair`).
"""

from __future__ import annotations

import contextlib
import tomllib
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint.exceptions import AssumptionWarning, FlexJointError
from flexjoint.model.generic_drives import describe, generic_drives
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.model.sources import urdf_text
from flexjoint.model.urdf_content import transmission_ratios


def _table_ratios(origin: str) -> dict[str, float]:
    """``gear_ratio`` per joint written in the drive table of ``origin`` (``"table:PATH"``)."""
    if not origin.startswith("table:"):
        return {}
    try:
        joints = tomllib.loads(Path(origin[len("table:") :]).read_text()).get("joints", {})
    except (OSError, UnicodeError, tomllib.TOMLDecodeError):
        return {}
    return {
        str(name): float(entry["gear_ratio"])
        for name, entry in joints.items()
        if isinstance(entry, dict) and isinstance(entry.get("gear_ratio"), (int, float))
    }


def drives_record(robot: FlexibleJointRobot) -> dict[str, Any]:
    """The JSON-ready record of the robot's drives (module docstring)."""
    source = robot.source
    origin = source.drives_origin if source is not None and source.drives_origin else "given"
    urdf_ratios: dict[str, float | str] = {}
    if source is not None and source.kind != "unknown":
        try:
            urdf_ratios = transmission_ratios(ET.fromstring(urdf_text(source)))
        except (OSError, ET.ParseError):
            urdf_ratios = {}
    ratios = {k: v for k, v in urdf_ratios.items() if isinstance(v, float)}
    ratios.update(_table_ratios(origin))
    joints = {}
    effort = np.asarray(robot.model.effortLimit, dtype=float)
    for i, name in enumerate(robot.joint_names):
        drive = robot.drives[name]
        joints[name] = {
            "I_m": drive.inertia,
            "B_m": drive.damping,
            "K_s": drive.stiffness,
            "gear_ratio": ratios.get(name),
            "torque_limit": drive.torque_limit,
            "source": origin,
            "link_damping": float(robot.link_damping[i]),
            "link_coulomb": float(robot.link_coulomb[i]),
            "urdf_effort": float(effort[i]) if i < len(effort) and np.isfinite(effort[i]) else None,
        }
    record: dict[str, Any] = {"origin": origin, "joints": joints}
    if origin == "generic" and source is not None:
        _, notes = generic_drives(robot.model, source.drives_period)
        record["rule"] = describe(notes, source.drives_period)
        record["period"] = source.drives_period
    return record


def inertia_record(robot: FlexibleJointRobot) -> list[dict[str, Any]]:
    """Per link whose inertia the load repaired: link, moved [kg m^2], relative, before, after."""
    from flexjoint.model.validation import check_urdf_tree

    source = robot.source
    if source is None or not source.repair_inertia:
        return []
    try:
        root = ET.fromstring(urdf_text(source))
        repairs = check_urdf_tree(root, "URDF", source.locked_joints, repair_inertia=True)
    except (OSError, ET.ParseError, FlexJointError):
        return []
    return [r.to_dict() for r in repairs]


@contextlib.contextmanager
def said_assumptions() -> Iterator[None]:
    """Print each :class:`AssumptionWarning` as one ``assumed: ...`` line on stdout.

    Inside the block, every time (not once per place); other warnings as usual.
    """
    show = warnings.showwarning

    def showwarning(message: Any, category: Any, *args: Any, **kwargs: Any) -> None:
        if issubclass(category, AssumptionWarning):
            print(f"assumed: {' '.join(str(message).split())}", flush=True)
        else:
            show(message, category, *args, **kwargs)

    with warnings.catch_warnings():
        warnings.simplefilter("always", AssumptionWarning)
        warnings.showwarning = showwarning
        yield


def _values(joints: dict[str, Any], key: str) -> str:
    values = [j[key] for j in joints.values()]
    if any(v is None for v in values):
        return "rigid" if key == "K_s" else "-"
    lo, hi = min(values), max(values)
    return f"{lo:.3g}" if lo == hi else f"{lo:.3g}..{hi:.3g}"


def drive_lines(record: dict[str, Any]) -> list[str]:
    """What :func:`drives_record` says, one line each (printed by ``flexjoint simulate``)."""
    joints = record["joints"]
    origin = record["origin"]
    where = {
        "generic": f"generic on all {len(joints)} joints",
        "given": "given in code",
    }.get(origin, f"drive table {origin[len('table:') :]}")
    if "rule" in record:
        return [f"drives: {record['rule']} (docs/your_own_arm.md, drives)", *lines_of_links(joints)]
    lines = [
        f"drives: {where}: I_m {_values(joints, 'I_m')} kg m^2, B_m {_values(joints, 'B_m')} "
        f"N m s/rad, K_s {_values(joints, 'K_s')} N m/rad"
    ]
    return lines + lines_of_links(joints)


def lines_of_links(joints: dict[str, Any]) -> list[str]:
    """The URDF's link damping and friction in use, and the torque or effort limits."""
    damping, coulomb = _values(joints, "link_damping"), _values(joints, "link_coulomb")
    lines = []
    lines.append(
        f"URDF <dynamics> in use on the links: damping {damping} N m s/rad, friction "
        f"{coulomb} N m (FlexibleJointRobot(urdf_friction=False) removes them)"
    )
    limits = [j["torque_limit"] for j in joints.values()]
    efforts = [j["urdf_effort"] for j in joints.values() if j["urdf_effort"]]
    if any(v is not None for v in limits):
        lines.append(f"torque limits applied: {_values(joints, 'torque_limit')} N m")
    elif efforts:
        lines.append(
            f"URDF effort limits ({min(efforts):g}..{max(efforts):g} N m): not applied "
            "(robot.with_torque_limits(...) or torque_limit in a drive table applies them)"
        )
    return lines


__all__ = [
    "drive_lines",
    "drives_record",
    "inertia_record",
    "lines_of_links",
    "said_assumptions",
]
