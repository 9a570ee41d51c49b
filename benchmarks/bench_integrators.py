"""Accuracy per cost of every integrator on every arm of docs/arms.md and IRIS's scenarios.

Run ``python benchmarks/bench_integrators.py [--seconds 1] [--repeat 3] [--arms ur5 panda]
[--json out.json]``. For each arm (``arm_scenario(arm)`` with its defaults: designed gains,
the tool on a plane, 1 ms ticks) and each IRIS scenario, every candidate of
:data:`CANDIDATES` runs the same controller in the whole-run native loop; its row gives the
median wall time of ``--repeat`` runs (candidates alternated, so load changes hit them all)
and the largest ``|q - q_fine|`` [rad] over the run against a fine reference: RK4 with
steps of 1/80 of a tick (1.25e-5 s at 1 ms), itself checked against rk8 with steps of 1/16
of a tick (column "reference check"). A candidate that diverges or hits dopri5's
step limit gets an error of ``inf``. The table ends with the choice the data make: per
arm the cheapest candidate within :data:`TARGET`, and the cheapest candidate within it on
every arm (docs/integrators.md reads this table).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from typing import Any

import numpy as np

from flexjoint.benchmarking.arms import all_arms, label
from flexjoint.exceptions import FlexJointError
from flexjoint.files import write_text
from flexjoint.scenarios import SCENARIOS
from flexjoint.scenarios.any_arm import arm_scenario

#: The accuracy asked of the default [rad].
TARGET = 1e-9
#: (label, integrator, max_step in ticks, rtol or None)
CANDIDATES: tuple[tuple[str, str, float | None, float | None], ...] = (
    ("auto (default)", "auto", None, None),
    ("rk4 T/10", "rk4", 0.1, None),
    ("rk4 T/4", "rk4", 0.25, None),
    ("rk4 T/2", "rk4", 0.5, None),
    ("rk8 T", "rk8", 1.0, None),
    ("rk8 T/2", "rk8", 0.5, None),
    ("rk8 T/4", "rk8", 0.25, None),
    ("dopri5 1e-9", "dopri5", 1.0, 1e-9),
    ("dopri5 1e-10", "dopri5", 1.0, 1e-10),
    ("dopri5 1e-11", "dopri5", 1.0, 1e-11),
)
IRIS = ("iris-known", "iris-adaptive-robust")
FINE = 1.0 / 80
#: What "auto" chose, per built scenario (id).
CHOSEN: dict[int, str] = {}


def build(arm: str, seconds: float) -> Any:
    """The built scenario of an arm of docs/arms.md or an IRIS scenario name."""
    if arm in IRIS:
        return SCENARIOS[arm].build(seconds, backend="native")
    return arm_scenario(arm, duration=seconds, backend="native")


def run(built: Any, integrator: str, ticks: float | None, rtol: float | None) -> tuple[float, Any]:
    """(wall [s], q (N, n) or None when the run failed) of one native-loop run."""
    period = built.controller.period
    step = None if ticks is None else ticks * period
    options: dict[str, Any] = {"integrator": integrator, "max_step": step}
    if rtol is not None:
        options.update(rtol=rtol, atol=rtol * 1e-2)
    start = time.perf_counter()
    try:
        log = built.simulate(progress=False, loop="native", **options)
    except FlexJointError:
        return time.perf_counter() - start, None
    wall = time.perf_counter() - start
    if log.metadata.get("status") == "diverged":
        return wall, None
    if "integrator_choice" in log.metadata:
        CHOSEN[id(built)] = log.metadata["integrator_choice"]["reason"]
    return wall, log.q


def arm_rows(arm: str, seconds: float, repeat: int) -> list[dict[str, Any]]:
    """One row per candidate: wall median [s], error [rad], derivatives are not counted."""
    built = build(arm, seconds)
    _, q_fine = run(built, "rk4", FINE, None)
    _, q_check = run(built, "rk8", 1.0 / 16, None)
    check = float(np.max(np.abs(q_check - q_fine)))
    walls: dict[str, list[float]] = {c[0]: [] for c in CANDIDATES}
    errors: dict[str, float] = {}
    for _ in range(repeat):
        for name, integrator, ticks, rtol in CANDIDATES:
            wall, q = run(built, integrator, ticks, rtol)
            walls[name].append(wall)
            ok = q is not None and q.shape == q_fine.shape and np.all(np.isfinite(q))
            errors[name] = float(np.max(np.abs(q - q_fine))) if ok else math.inf
    return [
        {
            "arm": label(arm),
            "candidate": c[0],
            "wall": statistics.median(walls[c[0]]),
            "error": errors[c[0]],
            "reference_check": check,
            "auto": CHOSEN.get(id(built), ""),
        }
        for c in CANDIDATES
    ]


def choice(rows: list[dict[str, Any]]) -> tuple[str | None, dict[str, str]]:
    """(the cheapest candidate within TARGET on every arm, or None; per arm its cheapest)."""
    arms = sorted({r["arm"] for r in rows})
    best: dict[str, str] = {}
    for arm in arms:
        ok = [r for r in rows if r["arm"] == arm and r["error"] <= TARGET]
        best[arm] = min(ok, key=lambda r: r["wall"])["candidate"] if ok else "none"
    total: dict[str, float] = {}
    for name, *_ in CANDIDATES:
        mine = [r for r in rows if r["candidate"] == name]
        if all(r["error"] <= TARGET for r in mine):
            total[name] = sum(r["wall"] for r in mine)
    return (min(total, key=total.__getitem__) if total else None), best


def table(rows: list[dict[str, Any]]) -> str:
    """The markdown table: one line per arm, wall [ms] and error per candidate."""
    head = "| arm | " + " | ".join(c[0] for c in CANDIDATES) + " | reference check |"
    lines = [head, "| --- |" + " ---: |" * (len(CANDIDATES) + 1)]
    for arm in dict.fromkeys(r["arm"] for r in rows):
        cells = []
        for name, *_ in CANDIDATES:
            r = next(r for r in rows if r["arm"] == arm and r["candidate"] == name)
            err = "fail" if math.isinf(r["error"]) else f"{r['error']:.1e}"
            cells.append(f"{1e3 * r['wall']:.0f} ms, {err}")
        check = next(r["reference_check"] for r in rows if r["arm"] == arm)
        lines.append(f"| {arm} | " + " | ".join(cells) + f" | {check:.1e} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="simulated time [s]")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs of each candidate")
    parser.add_argument("--arms", nargs="*", default=None, help="arms (default: all + IRIS)")
    parser.add_argument("--json", default=None, help="also write the rows here (atomically)")
    args = parser.parse_args(argv)
    arms = args.arms or [*all_arms(), *IRIS]
    rows: list[dict[str, Any]] = []
    for arm in arms:
        rows += arm_rows(arm, args.seconds, args.repeat)
        print(table([r for r in rows if r["arm"] == label(arm)]).splitlines()[-1], flush=True)
        if args.json:
            write_text(args.json, json.dumps(rows, indent=1))
    print(f"\n{args.seconds:g} s a run, median of {args.repeat}; cells: wall, max |q - q_fine|")
    print(table(rows))
    every, best = choice(rows)
    print(f"\nwithin {TARGET:g} rad on every arm, cheapest in total: {every}")
    for arm, name in best.items():
        chose = next(r["auto"] for r in rows if r["arm"] == arm)
        print(f"- {arm}: {name}; auto chose {chose.split(':')[0]}")


if __name__ == "__main__":
    main()
