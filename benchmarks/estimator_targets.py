"""The targets of issue 20: the realistic-sensor scenarios with their estimator, seeds 0 and 1.

    python benchmarks/estimator_targets.py [--out docs/figures] [--workers 2] [--quick]

Runs ``iris-known-sensors``, ``iris-adaptive-robust-sensors`` and
``panda-table-sensors`` as the scenarios build them (the estimator of the
scenario's choice, docs/estimation.md), with sensor seeds 0 and 1, once with the
presets' delay and once with 3 more ticks of delay on every signal (the estimator
told about it), plus the ideal-sensor run of each (``iris-known``,
``iris-adaptive-robust``, ``panda-table``: its max |u| is the reference of the
input target). Records, from the plant's truth: the status (flexjoint.analysis.status),
max |q - q_d| and the force error (IRIS: after 3 s, in % of lambda_d), the tool
path error (Panda: after 1 s, mm), max |u| and its ratio to the ideal run's.
Writes ``estimator_targets.json`` and ``estimator_targets.md`` atomically under
``--out`` and prints the Markdown table. The presets are not changed.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from flexjoint import simulate
from flexjoint.analysis.metrics import run_metrics
from flexjoint.analysis.taskspace_metrics import relative_force_error, tool_path_error
from flexjoint.estimation import settings_for
from flexjoint.files import write_text
from flexjoint.scenarios import build, get_scenario
from flexjoint.scenarios.base import ESTIMATED_DERIVATIVES

#: (scenario with sensors, its ideal twin, the settle time of its targets [s]).
CASES = (
    ("iris-known-sensors", "iris-known", 3.0),
    ("iris-adaptive-robust-sensors", "iris-adaptive-robust", 3.0),
    ("panda-table-sensors", "panda-table", 1.0),
)
SEEDS = (0, 1)
EXTRA_DELAY = (0, 3)


def run(name: str, seed: int | None, extra: int, settle: float, duration: float) -> dict[str, Any]:
    """One run's numbers (``seed`` None: the ideal scenario ``name``)."""
    start = time.perf_counter()
    if seed is None:
        b = build(name, duration)
        plant, controller = b.plant, b.controller
        log = b.simulate(progress=False, raise_on_divergence=False)
    else:
        scenario = get_scenario(name)
        assert scenario.sensors is not None
        sensors = scenario.sensors(seed)
        sensors = sensors.with_delay(sensors.q.delay + extra)  # the estimator is told
        chosen = settings_for(scenario.estimator, sensors, **dict(scenario.estimator_options))
        plant, controller, x0, _ = scenario.builder(
            estimator=chosen, derivatives=ESTIMATED_DERIVATIVES
        )
        log = simulate(
            plant,
            controller,
            x0,
            duration,
            sensors=sensors,
            progress=False,
            raise_on_divergence=False,
            metadata={"scenario": name},
        )
    wall = time.perf_counter() - start
    m = run_metrics(log, settle)
    row: dict[str, Any] = {
        "scenario": name,
        "seed": seed,
        "extra_delay": extra,
        "status": m.status,
        "max_q_error": m.max_tracking_error,
        "force_error_pct": float("nan"),
        "tool_path_mm": float("nan"),
        "max_u": m.max_input,
        "max_u_step": m.max_input_step,
        "wall_s": wall,
        "loop": log.metadata.get("loop"),
        "estimator": log.metadata.get("estimator", {}).get("kind", "none"),
    }
    if log.metadata.get("status") == "completed":
        row["force_error_pct"] = 100.0 * relative_force_error(log, settle)
        if name.startswith("panda"):
            ref = controller.motion.reference
            row["tool_path_mm"] = 1e3 * tool_path_error(log, plant.system, ref, settle=settle)
    return row


def table(rows: list[dict[str, Any]], ideal: dict[str, float]) -> str:
    """The Markdown table of ``rows``; ``ideal`` maps a scenario to its ideal run's max |u|."""
    out = [
        "| scenario | seed | extra delay | estimator | status | max abs(q - q_d) [rad] | "
        "force error [% of lambda_d] | tool path [mm] | max abs(u) [N m] | u / ideal |",
        "| --- | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        ratio = r["max_u"] / ideal[r["scenario"]] if r["scenario"] in ideal else float("nan")
        out.append(
            f"| `{r['scenario']}` | {r['seed'] if r['seed'] is not None else 'ideal'} | "
            f"{r['extra_delay']} | {r['estimator']} | {r['status']} | {r['max_q_error']:.3g} | "
            f"{r['force_error_pct']:.3g} | {r['tool_path_mm']:.3g} | {r['max_u']:.3g} | "
            f"{ratio:.2f} |"
        )
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Run the cases (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="seed 0, no extra delay, 1.5 s")
    parser.add_argument("--only", default=None, help="one scenario with sensors (and its twin)")
    args = parser.parse_args(argv)
    jobs = []
    cases = [c for c in CASES if args.only in (None, c[0])]
    for noisy, clean, settle in cases:
        duration = 1.5 if args.quick else get_scenario(noisy).duration
        settle = min(settle, 0.6 * duration)
        jobs.append((clean, None, 0, settle, duration))
        for seed in SEEDS[:1] if args.quick else SEEDS:
            for extra in EXTRA_DELAY[:1] if args.quick else EXTRA_DELAY:
                jobs.append((noisy, seed, extra, settle, duration))
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(run, *zip(*jobs, strict=True)))
    ideal = {
        noisy: next(r["max_u"] for r in rows if r["scenario"] == clean) for noisy, clean, _ in cases
    }
    text = table(rows, ideal)
    print(text)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        stem = "estimator_targets" if args.only is None else f"estimator_targets_{args.only}"
        write_text(args.out / f"{stem}.md", text)
        write_text(args.out / f"{stem}.json", json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
