"""A small Monte Carlo of ``iris-adaptive-robust`` (10 s each) on 2 processes, extrapolated.

Run ``python benchmarks/bench_monte_carlo.py [RUNS] [rk4|dopri5]`` (default 60 runs, RK4).
Each run builds the scenario afresh and simulates it in the whole-run native loop
(``simulate(loop="auto")``); the wall time of all runs on a pool of 2 worker processes
(process start-up included) is scaled to 1,000 runs, next to the estimate from the median
CPU time per run on 2 free cores.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor


def one(integrator: str) -> float:
    """CPU time [s] of one build and 10 s run."""
    from flexjoint.scenarios import SCENARIOS

    start = time.process_time()
    built = SCENARIOS["iris-adaptive-robust"].build(10.0, backend="native")
    log = built.simulate(progress=False, integrator=integrator)
    assert log.metadata["loop"] == "native", log.metadata.get("loop_reason")
    return time.process_time() - start


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 60
    integrator = sys.argv[2] if len(sys.argv) > 2 else "rk4"
    start = time.perf_counter()
    with ProcessPoolExecutor(2) as pool:
        cpu = sorted(pool.map(one, [integrator] * runs))
    wall = time.perf_counter() - start
    median = cpu[len(cpu) // 2]
    print(
        f"{runs} runs ({integrator}) on 2 processes: wall {wall:.1f} s, CPU per run median "
        f"{median:.3f} s; 1000 runs: {wall / runs * 1000 / 60:.1f} min at this rate, "
        f"{median * 1000 / 2 / 60:.1f} min from the CPU per run on 2 free cores"
    )


if __name__ == "__main__":
    main()
