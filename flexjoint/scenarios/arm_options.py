"""The any-arm options of ``flexjoint simulate --robot`` and what the scenario chose.

:func:`add_arm_arguments` adds ``--tool``, ``--surface``, ``--force``, ``--rigid``,
``--q0``, ``--period``, ``--margin``, ``--drives`` and (:func:`add_urdf_arguments`)
``--repair-inertia`` and ``--package-dirs`` to a parser; :func:`arm_from_args` builds
:func:`~.any_arm.arm_scenario` from the parsed options (and prints its choices and
assumptions, :func:`choices`); every bad value is a :class:`~flexjoint.exceptions.FlexJointError`
raised before the run (the command's exit status 2).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from flexjoint.model.assumptions import drive_lines, drives_record
from flexjoint.scenarios.any_arm import DURATION, arm_scenario
from flexjoint.scenarios.arm_start import SPHERE_RADIUS
from flexjoint.scenarios.base import Built
from flexjoint.scenarios.errors import ScenarioError


def add_arm_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of :func:`~.any_arm.arm_scenario` (used with ``--robot``)."""
    g = parser.add_argument_group("any arm (with --robot)")
    g.add_argument("--tool", default=None, help="the frame on the surface (default: chosen)")
    g.add_argument(
        "--surface",
        default="plane",
        help="plane (a table under the tool; a wall for a horizontal arm) or sphere "
        f"(a ball of radius {SPHERE_RADIUS:g} m under it); default plane",
    )
    g.add_argument("--force", type=float, default=10.0, help="normal force [N], default 10")
    g.add_argument("--rigid", default="", metavar="JOINT,...", help="joints without a spring")
    g.add_argument(
        "--q0", default=None, metavar='"v1,v2,..."', help="the start [rad or m] (default: chosen)"
    )
    g.add_argument("--period", type=float, default=1e-3, help="control period [s] (default 0.001)")
    g.add_argument(
        "--margin",
        type=float,
        default=2.0,
        help="gain margin of the designed gains, >= 1 (default 2; docs/gain_design.md)",
    )
    g.add_argument(
        "--drives",
        default=None,
        metavar="FILE.toml",
        help="a drive table (default: the URDF's sidecar, else generic drives scaled to the arm)",
    )
    add_urdf_arguments(parser)


def add_urdf_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--repair-inertia`` and ``--package-dirs`` (commands that load or draw a URDF)."""
    g = parser.add_argument_group("URDF files")
    g.add_argument(
        "--repair-inertia",
        action="store_true",
        help="replace link inertias no body can have by the nearest physical ones (said per "
        "link; docs/your_own_arm.md)",
    )
    g.add_argument(
        "--package-dirs",
        nargs="+",
        default=[],
        metavar="DIR",
        help="more folders to search for package:// meshes (after the URDF's folder and its "
        "ancestors, and ROS_PACKAGE_PATH)",
    )


def arm_from_args(args: argparse.Namespace) -> Built:
    """:func:`~.any_arm.arm_scenario` from parsed options; prints what it chose.

    Raises
    ------
    ScenarioError
        An IRIS-only option (``--order``, ``--base-parameters``) with ``--robot``; and
        whatever :func:`~.any_arm.arm_scenario` refuses.
    """
    if args.robot is None:
        raise ScenarioError(
            "--drives and --repair-inertia go with --robot (a URDF or an example-robot-data "
            "name); the named scenarios have their own robots"
        )
    if getattr(args, "order", None) is not None or getattr(args, "base_parameters", False):
        raise ScenarioError(
            "--order and --base-parameters are options of the IRIS scenarios; leave them out "
            "with --robot"
        )
    options: dict[str, Any] = {}
    if getattr(args, "derivatives", None) is not None:
        options["derivatives"] = args.derivatives
    if getattr(args, "drives", None) is not None:
        options["drives"] = args.drives
    built = arm_scenario(
        args.robot,
        repair_inertia=getattr(args, "repair_inertia", False),
        package_dirs=getattr(args, "package_dirs", ()),
        tool=args.tool,
        surface=args.surface,
        force=args.force,
        rigid=args.rigid,
        duration=DURATION if args.duration is None else args.duration,
        q0=args.q0,
        backend=args.backend,
        period=args.period,
        margin=args.margin,
        progress=_progress,
        **options,
    )
    for line in choices(built):
        print(line, flush=True)
    return built


def _progress(line: str) -> None:
    """A progress line of the scenario's build, on stderr (before a step of seconds)."""
    print(f"flexjoint: {line}", file=sys.stderr, flush=True)


def choices(built: Built) -> list[str]:
    """What an any-arm scenario chose, one line each: tool, start, surface, gains."""
    m = built.metadata
    lines = [
        f"robot: {m['scenario'].split(':', 1)[-1]} ({len(m['q0'])} joints; free: "
        f"{', '.join(m['free_joints'])})",
        f"tool: {m['tool_reason']}",
        f"start: {m['start_reason']}; q0 = [{', '.join(f'{v:.4g}' for v in m['q0'])}]",
    ]
    lines += [f"  (no gains designed at start {r})" for r in m["starts_rejected"]]
    kind = m["surface"]["kind"]
    lines.append(
        f"surface: {kind} through the tool at the start, normal "
        f"[{', '.join(f'{v:.3g}' for v in m['surface_normal'])}]; force {m['force']:g} N"
    )
    clear = m.get("surface_clearance") or {}
    if clear.get("distance") is not None:
        lines.append(
            f"  closest link to the table over the run (not the tool's): {clear['link']}, "
            f"{1e3 * clear['distance']:.3g} mm (collision geometry)"
        )
    lines += drive_lines(drives_record(built.plant.robot))
    g = m["gains"]
    lines.append(
        f"gains ({m['gains_source']}): K_lD {_span(g['K_lD'])}, Lambda_l {_span(g['Lambda_l'])}, "
        f"k_I {_span(g['k_I'])}, K_tD {_span(g['K_tD'])}, Lambda_t {_span(g['Lambda_t'])}"
    )
    if m["rigid"]:
        lines.append(f"rigid joints: {', '.join(m['rigid'])}")
    return lines


def _span(values: list[float]) -> str:
    if not values:  # a torque-stage gain with every joint rigid
        return "none (no flexible joint)"
    lo, hi = min(values), max(values)
    return f"{lo:.3g}" if lo == hi else f"{lo:.3g}..{hi:.3g}"


__all__ = ["add_arm_arguments", "add_urdf_arguments", "arm_from_args", "choices"]
