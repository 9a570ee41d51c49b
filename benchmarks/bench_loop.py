"""10 s of ``iris-adaptive-robust``: the Python loop against the whole-run native loop.

Run ``python benchmarks/bench_loop.py [--seconds 10] [--repeat 5]``. Each row is the median
wall time of ``--repeat`` runs (fresh objects each, building not timed) of the scenario with
the compiled plant and controller, one row per loop and integrator, all in one process, the
rows alternated so that load changes hit all of them: the Python loop (``loop="python"``,
the compiled kernels called once per tick), and the native loop (``loop="native"``) with the
default RK4 (steps of 1e-4 s), with dopri5, and with rk8 in one step of 1e-3 s a tick. The
accuracy column is the largest ``|q - q_fine|`` [rad] over the run against RK4 at 1.25e-5 s
(the same controller, native loop): the cost of each integrator's speed.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from flexjoint.scenarios import SCENARIOS

NAME = "iris-adaptive-robust"
#: (label, loop, integrator, max_step [s])
ROWS = (
    ("Python loop, RK4 1e-4 s", "python", "rk4", 1e-4),
    ("native loop, RK4 1e-4 s (default)", "native", "rk4", 1e-4),
    ("native loop, dopri5", "native", "dopri5", 1e-4),
    ("native loop, rk8 1e-3 s", "native", "rk8", 1e-3),
)


def run(seconds: float, loop: str, integrator: str, max_step: float) -> tuple[float, np.ndarray]:
    """(wall [s], q (N, n)) of one run."""
    built = SCENARIOS[NAME].build(seconds, backend="native")
    start = time.perf_counter()
    log = built.simulate(progress=False, loop=loop, integrator=integrator, max_step=max_step)
    wall = time.perf_counter() - start
    assert log.metadata["loop"] == loop, log.metadata.get("loop_reason")
    return wall, log.q


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs of each row")
    args = parser.parse_args(argv)
    walls: dict[str, list[float]] = {label: [] for label, *_ in ROWS}
    q: dict[str, np.ndarray] = {}
    for _ in range(args.repeat):
        for label, loop, integrator, max_step in ROWS:
            wall, q[label] = run(args.seconds, loop, integrator, max_step)
            walls[label].append(wall)
    _, q_fine = run(args.seconds, "native", "rk4", 1e-4 / 8)
    base = statistics.median(walls[ROWS[0][0]])
    print(f"{NAME}, {args.seconds:g} s, median of {args.repeat}")
    print("| loop and integrator | wall [s] | / Python loop | max abs(q - q_fine) [rad] |")
    print("| --- | ---: | ---: | ---: |")
    for label, *_ in ROWS:
        wall = statistics.median(walls[label])
        err = float(np.max(np.abs(q[label] - q_fine)))
        print(f"| {label} | {wall:.3f} | {wall / base:.2f} | {err:.1e} |")


if __name__ == "__main__":
    main()
