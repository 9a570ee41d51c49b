"""Benchmark the gain design and the set-up of a scenario built before (issues 19 and 23).

Run ``python benchmarks/bench_design.py [--repeat 5] [ARM ...]``. For each arm (the cases
of tests/design_cases.py: the tool on a table through it at a fixed start, the free joints
moving 0.1 rad over 3 s, 10 N): the first design (``design_gains(system, 1e-3,
reference=ref, cache=False)``: the rate search and the whole-loop check, nothing kept),
and ``arm_scenario(ARM)`` built again after a first build (the arm, the start and the
gains kept: :mod:`flexjoint.scenarios.arm_cache`, :mod:`flexjoint.controllers.tuning.cache`).
Medians over the repeats, one run; the machine may be loaded by other work (say so when
quoting).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from design_cases import CASES, design_case  # noqa: E402

from flexjoint.controllers.tuning.design import design_gains  # noqa: E402
from flexjoint.scenarios.any_arm import arm_scenario  # noqa: E402


def _median(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("arms", nargs="*", default=list(CASES))
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"{'arm':8} {'joints':>6} {'first design [s]':>17} {'first build [s]':>16} "
          f"{'built again [ms]':>17}")  # fmt: skip
    for name in args.arms:
        system, ref, _ = design_case(name)
        design = _median(
            lambda s=system, r=ref: design_gains(s, 1e-3, reference=r, cache=False), args.repeat
        )
        t = time.perf_counter()
        arm_scenario(name)
        first = time.perf_counter() - t
        again = _median(lambda a=name: arm_scenario(a), args.repeat)
        print(f"{name:8} {system.n:6d} {design:17.2f} {first:16.2f} {1e3 * again:17.1f}")


if __name__ == "__main__":
    main()
