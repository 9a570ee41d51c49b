"""The acceptance table of docs/arms.md: every serial arm on a plane (``flexjoint arms``).

Each row is :func:`~flexjoint.scenarios.any_arm.arm_scenario` with its defaults
(designed gains, the tool on a plane at 10 N, the free joints moving, 3 s), run to the
end; its status comes from :func:`~flexjoint.analysis.status.run_status` (through
:func:`~flexjoint.analysis.metrics.run_metrics`) over the settle window, its step time from
replaying the run's own measurements through a reset controller (:func:`step_time`).
The page says which command made it, when, on which commit and backend; it is written
atomically (:func:`flexjoint.files.write_text`).
"""

from __future__ import annotations

import argparse
import math
import shlex
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flexjoint._version import __version__
from flexjoint.analysis.metrics import run_metrics
from flexjoint.analysis.status import SettleTolerances
from flexjoint.benchmarking.timing import summary, timed
from flexjoint.exceptions import FlexJointError
from flexjoint.files import write_text
from flexjoint.model.example_robots import NOT_SERIAL, SERIAL_ARMS
from flexjoint.model.sources import data_path
from flexjoint.plant.measurement import Measurement
from flexjoint.scenarios.any_arm import DURATION, arm_scenario
from flexjoint.scenarios.arm_start import MOTION, WELL_CONDITIONED
from flexjoint.scenarios.link_geometry import TABLE_HALF_WIDTH, TOUCHING

#: The hand-written URDFs of the table (files of ``urdf/``, shipped as flexjoint.data).
URDF_ARMS: tuple[str, ...] = ("planar3_continuous.urdf", "prismatic_arm.urdf")
#: Ticks replayed per timing pass, and passes (after one warm-up pass).
TIMING_TICKS, TIMING_PASSES = 300, 5


def urdf_file(name: str) -> Path:
    """A file of :data:`URDF_ARMS`: in the installed ``flexjoint.data``, else in the checkout.

    (Run from a source checkout on ``PYTHONPATH`` while another checkout is installed,
    ``flexjoint.data`` is the installed one's ``urdf/``; the checkout's own is used then.)
    """
    path = data_path(name)
    if not path.is_file():
        path = Path(__file__).resolve().parents[2] / "urdf" / name
    return path


def all_arms() -> list[str]:
    """Every row of the table: the serial arms of example-robot-data, then the URDFs."""
    return [*SERIAL_ARMS, *(str(urdf_file(u)) for u in URDF_ARMS)]


def label(arm: str) -> str:
    """A row's name: the example-robot-data name, or the URDF's file name."""
    return Path(arm).name if arm.endswith(".urdf") else arm


def step_time(controller: Any, measurements: Sequence[Measurement]) -> dict[str, float]:
    """Median, IQR, p90 [us] of ``controller.step`` replayed on ``measurements`` (reset first)."""
    items = list(measurements[:TIMING_TICKS])
    out: list[int] = []
    for p in range(TIMING_PASSES + 1):  # pass 0 warms up and is dropped
        controller.reset()
        timed((controller.step,), items, out)
        if p == 0:
            out = []
    return summary(out)


def arm_row(
    arm: str, duration: float = DURATION, backend: str = "auto", repair_inertia: bool = False
) -> dict[str, Any]:
    """One row: build ``arm``'s scenario, run it, judge it, time its controller step.

    A scenario that cannot be built gives a row with status ``"failed to build: ..."``.
    ``repair_inertia``: a URDF's unphysical inertias repaired (docs/your_own_arm.md).
    """
    row: dict[str, Any] = {"arm": label(arm)}
    try:
        built = arm_scenario(arm, duration=duration, backend=backend, repair_inertia=repair_inertia)
    except FlexJointError as exc:
        return {**row, "status": f"failed to build: {' '.join(str(exc).split())}"}
    ctrl, kept = built.controller, []
    inner = ctrl.step

    def step(m: Measurement) -> Any:
        kept.append(m)
        return inner(m)

    ctrl.step = step  # type: ignore[method-assign,assignment]
    started = time.perf_counter()
    log = built.simulate(progress=False, raise_on_divergence=False)
    wall = time.perf_counter() - started
    ctrl.step = inner  # type: ignore[method-assign]
    meta = built.metadata
    metrics = run_metrics(log, meta["settle"])
    lam_d = float(np.max(np.abs(log.lam_des))) if len(log) else float("nan")
    g = meta["gains"]
    return {
        **row,
        "n": len(meta["q0"]),
        "free": len(meta["free_joints"]),
        "tool": meta["tool"],
        "tool_reason": meta["tool_reason"],
        "start": meta["start"],
        "start_reason": meta["start_reason"],
        "starts_rejected": meta["starts_rejected"],
        "surface": meta["surface_kind"],
        "normal": meta["surface_normal"],
        "clearance": meta.get("surface_clearance") or {},
        "status": metrics.status,
        "reason": metrics.reason,
        "settle": metrics.settle,
        "tracking": metrics.max_tracking_error,
        "force": metrics.max_force_error,
        "force_percent": 100.0 * metrics.max_force_error / lam_d if lam_d > 0 else float("nan"),
        "max_u": metrics.max_input,
        "step": step_time(ctrl, kept),
        "backend": f"{log.metadata.get('plant_backend')}/{log.metadata.get('controller_backend')}",
        "wall_s": wall,
        "Lambda_l": (min(g["Lambda_l"]), max(g["Lambda_l"])),
        "Lambda_t": (min(g["Lambda_t"]), max(g["Lambda_t"])),
    }


def _f(x: Any, fmt: str = ".2e") -> str:
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:{fmt}}"


def _normal(n: Any) -> str:
    return "[" + ", ".join(f"{v:.2g}" for v in n) + "]"


def _clear(c: dict) -> str:
    d = c.get("distance")
    return "no geometry" if d is None else f"{1e3 * d:.3g} ({c['link']})"


def _span(pair: tuple[float, float]) -> str:
    lo, hi = f"{pair[0]:.3g}", f"{pair[1]:.3g}"
    return lo if lo == hi else f"{lo}-{hi}"


def commit() -> str:
    """The git commit of the package's checkout (short hash, ``+changes`` if dirty)."""
    here = Path(__file__).resolve().parent

    def git(*args: str) -> str:
        run = subprocess.run(
            ["git", "-C", str(here), *args], capture_output=True, text=True, check=True, timeout=10
        )
        return run.stdout.strip()

    try:
        head = git("rev-parse", "--short", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return f"unknown (flexjoint {__version__}, not a git checkout)"
    return head + (" +uncommitted changes" if dirty else "")


def markdown(rows: Sequence[dict[str, Any]], command: str, duration: float) -> str:
    """The page: how it was made, the table, what failed and why, the choices, the left-outs."""
    tol = SettleTolerances()
    stable = sum(r["status"] == "stable" for r in rows)
    backends = sorted({r["backend"] for r in rows if "backend" in r})
    lines = [
        "# Every serial arm on a plane: the acceptance table of issue 10",
        "",
        f"Generated by `{command}` on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
        f"commit {commit()}, backend (plant/controller) {', '.join(backends) or 'n/a'}. Rerun "
        "that command to regenerate this page; nothing in it is written by hand.",
        "",
        "Each row is `flexjoint.scenarios.any_arm.arm_scenario(arm)` with its defaults, as "
        "`flexjoint simulate --robot ARM` runs it: the arm with its default locks and drives "
        "(a URDF's sidecar, else `flexjoint.model.robot.default_drive`), "
        "the tool frame and the start "
        "chosen by the scenario (columns tool, start; docs/arms_loading.md, any arm), a table "
        "through the tool at the start (a wall for an arm that moves in a horizontal plane; "
        "column normal, world frame) that no link but the tool's touches at the start or along "
        "the run (a start is taken only if every other link stays "
        f"{1e3 * TOUCHING:g} mm clear of the table box, {TABLE_HALF_WIDTH:g} m each way around "
        "the tool and down to the floor, by the links' collision geometry and coal: column "
        "closest link, `flexjoint.scenarios.link_geometry`), "
        f"gains designed for the arm and 1 ms (`design_gains`; no gain set by hand), the force "
        f"ramped to 10 N over 0.5 s, every free joint moving by {MOTION['revolute']:g} rad "
        f"({MOTION['prismatic']:g} m for a prismatic joint) over the whole {duration:g} s run. "
        "The status is `flexjoint.analysis.status.run_status` over the settle window "
        "(the last sixth "
        f"of the run): `stable` means every abs(q - q_d) <= {tol.tracking:g} rad and every "
        f"abs(lambda - lambda_d) <= {100 * tol.force:g} % of the force. The step time is the "
        "median of the controller's step replayed on the run's own measurements "
        f"({TIMING_TICKS} ticks x {TIMING_PASSES} passes).",
        "",
        f"**{stable} of {len(rows)} arms stable.**",
        "",
        "| arm | joints (free) | tool | surface | normal | closest link to surface [mm] "
        "| start | status "
        "| max abs(q - q_d) after settle [rad] "
        "| max abs(lambda - lambda_d) after settle [% of force] | max abs(u) [N m] "
        "| Lambda_l [1/s] | Lambda_t [1/s] | step median [us] | backend |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
        "| --- |",
    ]
    for r in rows:
        if "n" not in r:
            lines.append(f"| {r['arm']} | | | | | | | {r['status'].split(':')[0]} | | | | | | | |")
            continue
        lines.append(
            f"| {r['arm']} | {r['n']} ({r['free']}) | {r['tool']} | {r['surface']} "
            f"| {_normal(r['normal'])} | {_clear(r['clearance'])} | {r['start']} "
            f"| {r['status']} "
            f"| {_f(r['tracking'])} | {_f(r['force_percent'], '.2g')} | {_f(r['max_u'], '.3g')} "
            f"| {_span(r['Lambda_l'])} | {_span(r['Lambda_t'])} "
            f"| {_f(r['step']['median_us'], '.1f')} | {r['backend']} |"
        )
    bad = [r for r in rows if r["status"] != "stable"]
    lines += ["", "## Not stable", ""]
    lines += [f"- {r['arm']}: {r.get('reason') or r['status']}" for r in bad] or ["None."]
    lines += [
        "",
        "## What the scenario chose",
        "",
        f"A start is well conditioned when, all along the motion, the tool's speed along the "
        f"normal and its slowest speed along the surface are at least {WELL_CONDITIONED:g} of "
        "its fastest (`flexjoint.scenarios.arm_start.Conditioning`).",
        "",
    ]
    for r in rows:
        if "n" not in r:
            continue
        lines.append(f"- {r['arm']}: tool {r['tool_reason']}; start {r['start_reason']}")
        lines += [f"  - no gains designed at start {s}" for s in r["starts_rejected"]]
    lines += [
        "",
        "## Left out: not serial arms",
        "",
        "`flexjoint.model.example_robots.NOT_SERIAL`; the legged and humanoid robots of "
        "example-robot-data are out of scope.",
        "",
    ]
    lines += [f"- {name}: {why}" for name, why in NOT_SERIAL.items()]
    return "\n".join(lines) + "\n"


def arms_table(
    arms: Sequence[str] | None = None,
    out: str | Path | None = None,
    duration: float = DURATION,
    backend: str = "auto",
    command: str | None = None,
    echo: bool = False,
    repair_inertia: bool = False,
) -> tuple[list[dict[str, Any]], str]:
    """Run every arm (default :func:`all_arms`), write the page to ``out`` (atomically).

    Returns the rows and the Markdown. ``command`` is the line the page says made it
    (default: this process's command line); ``echo`` prints one line per arm as it goes;
    ``repair_inertia`` is :func:`arm_row`'s.
    """
    rows = []
    for arm in all_arms() if arms is None else list(arms):
        row = arm_row(arm, duration, backend, repair_inertia)
        if echo:
            print(
                f"{row['arm']}: {row['status']}"
                + (
                    f" ({_f(row['tracking'])} rad, {_f(row['force_percent'], '.2g')} %)"
                    if "n" in row
                    else ""
                ),
                flush=True,
            )
        rows.append(row)
    text = markdown(rows, command or shlex.join(["flexjoint", *sys.argv[1:]]), duration)
    if out is not None:
        write_text(out, text)
    return rows, text


def add_arms_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``arms`` sub-command (the acceptance table) to an ``argparse`` collection."""
    p = subparsers.add_parser("arms", help="every serial arm on a plane: the table of docs/arms.md")
    p.add_argument("--out", default="docs/arms.md", help="the page to write (default docs/arms.md)")
    p.add_argument(
        "--robots", nargs="+", default=None, help="only these arms (names or URDF paths)"
    )
    p.add_argument("--duration", type=float, default=DURATION, help="simulated time [s]")
    p.add_argument("--backend", default="auto", choices=("auto", "native", "python"))
    p.add_argument(
        "--repair-inertia",
        action="store_true",
        help="replace URDF link inertias no body can have by the nearest physical ones",
    )
    p.set_defaults(func=run_arms)
    return p


def run_arms(args: argparse.Namespace) -> int:
    """``flexjoint arms``: run the arms, write the page, say how many are stable; 0."""
    rows, _ = arms_table(
        args.robots,
        args.out,
        args.duration,
        args.backend,
        echo=True,
        repair_inertia=getattr(args, "repair_inertia", False),
    )
    stable = sum(r["status"] == "stable" for r in rows)
    print(f"{stable} of {len(rows)} arms stable; table: {args.out}")
    return 0


__all__ = [
    "TIMING_PASSES",
    "TIMING_TICKS",
    "URDF_ARMS",
    "add_arms_parser",
    "all_arms",
    "arm_row",
    "arms_table",
    "commit",
    "label",
    "markdown",
    "run_arms",
    "step_time",
    "urdf_file",
]
