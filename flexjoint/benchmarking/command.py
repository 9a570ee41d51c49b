"""The ``flexjoint bench`` command: its options (:func:`add_bench_parser`) and :func:`run`."""

from __future__ import annotations

import argparse
import json
import platform
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.benchmarking.cases import ARMS, ROBOTS, any_arm_case, arm_case, chain_case, iris_case
from flexjoint.benchmarking.loop import bench_native_loop
from flexjoint.benchmarking.report import markdown, plot_scaling
from flexjoint.benchmarking.sensing import bench_sensors
from flexjoint.benchmarking.timing import bench_case, bench_simulation
from flexjoint.files import write_text
from flexjoint.scenarios.any_arm import load_arm

#: Settings per mode: recorded ticks, timing passes, simulated seconds, chain sizes.
MODES: dict[str, dict[str, Any]] = {
    "full": dict(
        ticks=300,
        passes=10,
        sim_s=10.0,
        chain=(2, 4, 7, 10, 15, 20, 25, 30),
        chain_ticks=100,
        chain_passes=5,
    ),
    "quick": dict(ticks=30, passes=2, sim_s=0.5, chain=(2, 5, 10), chain_ticks=20, chain_passes=2),
}


def run(
    quick: bool = False,
    robots: Sequence[str] | None = None,
    simulation: bool = True,
    scaling: bool = True,
    repair_inertia: bool = False,
) -> dict[str, Any]:
    """Run the benchmarks: ``{"meta": ..., "rows": [...]}`` (see :mod:`flexjoint.benchmarking`).

    ``repair_inertia``: URDF arms with unphysical inertias repaired (docs/your_own_arm.md).
    """
    robots = ROBOTS if robots is None else robots
    for name in robots:  # every name checked before anything is timed
        if name != "iris" and name not in ARMS:
            load_arm(name, repair_inertia=repair_inertia)
    cfg = MODES["quick" if quick else "full"]
    rows: list[dict] = []
    started = time.perf_counter()
    for name in robots:
        if name == "iris":
            case = iris_case()
        else:
            case = arm_case(name) if name in ARMS else any_arm_case(name, repair_inertia)
        rows += bench_case(case, cfg["ticks"], cfg["passes"])
    if simulation:
        rows += bench_simulation(cfg["sim_s"])
        rows += bench_native_loop(cfg["sim_s"])
        rows += bench_sensors(cfg["sim_s"], repeats=2 if quick else 5)
    if scaling:
        for n in cfg["chain"]:
            rows += bench_case(
                chain_case(n), cfg["chain_ticks"], cfg["chain_passes"], False, python=False
            )
    meta = {
        "mode": "quick" if quick else "full",
        **{k: v for k, v in cfg.items()},
        "python": platform.python_version(),
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "machine": platform.machine(),
        "date": time.ctime(),
        "elapsed_s": time.perf_counter() - started,
    }
    return {"meta": meta, "rows": rows}


def add_bench_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``bench`` sub-command to an ``argparse`` sub-parser collection."""
    p = subparsers.add_parser("bench", help="benchmark controller steps, the floor, simulation")
    p.add_argument("--quick", action="store_true", help="a short run that proves it works")
    p.add_argument("--json", default=None, metavar="FILE", help="write the rows as JSON")
    p.add_argument("--plot", default=None, metavar="FILE", help="write the scaling figure (PNG)")
    p.add_argument(
        "--robots",
        nargs="+",
        default=list(ROBOTS),
        metavar="NAME|PATH.urdf",
        help=f"iris, or any example-robot-data name or URDF path (default: {' '.join(ROBOTS)}); "
        "arms other than ur5 and panda are timed on their any-arm scenario",
    )
    p.add_argument("--no-sim", action="store_true", help="skip the simulation-speed benchmark")
    p.add_argument("--no-scaling", action="store_true", help="skip the scaling benchmark")
    p.add_argument(
        "--repair-inertia",
        action="store_true",
        help="replace URDF link inertias no body can have by the nearest physical ones",
    )
    p.set_defaults(func=run_bench)
    return p


def run_bench(args: argparse.Namespace) -> int:
    """Run ``flexjoint bench`` from parsed arguments; print Markdown; return 0."""
    result = run(
        args.quick,
        getattr(args, "robots", None),
        not getattr(args, "no_sim", False),
        not getattr(args, "no_scaling", False) or bool(args.plot),
        getattr(args, "repair_inertia", False),
    )
    print(markdown(result), end="")
    if args.json:
        write_text(args.json, json.dumps(result, indent=1))  # atomic
    if args.plot:
        plot_scaling(result["rows"], args.plot)
    return 0


__all__ = ["MODES", "add_bench_parser", "run", "run_bench"]
