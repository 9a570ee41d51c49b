"""What one sweep run costs here, and the projected time of 10^5 runs on N workers.

Runs ``per_run_cost.toml`` (24 runs of 10 s of ``iris-adaptive-robust``) with
``flexjoint.sweeps.run_sweep`` on 1 and on 2 local workers, each into a fresh
database, and prints a Markdown table: wall time of the sweep, runs per second,
the median and 90th percentile of a run's own wall time on its worker
(``wall_s``: build, simulate, metrics), the fixed cost (cluster start and
stop), the CPU time of this process (the client and, for a local cluster,
the scheduler; the cluster's start and the first-run check included), and the
projection ``10^5 x median wall_s / N`` for a few N (what docs/scaling.md
reports).

    python benchmarks/sweeps/per_run_cost.py [--workers 1 2]
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from flexjoint.sweeps import load_spec, run_sweep

TOML_FILE = Path(__file__).with_name("per_run_cost.toml")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()
    sweep = load_spec(TOML_FILE)
    print(f"{sweep.size()} runs of {sweep.scenarios[0]}, {sweep.duration:g} s each\n")
    print(
        "| workers | sweep wall [s] | runs/s | run wall_s median [s] | p90 [s] | fixed cost [s] |"
        " client + scheduler CPU [s] | 10^5 runs on 2 / 16 / 64 / 256 workers [h] |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in args.workers:
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            cpu0 = resource.getrusage(resource.RUSAGE_SELF)
            df = run_sweep(sweep, Path(tmp) / "cost.db", workers=n, progress=False)
            cpu1 = resource.getrusage(resource.RUSAGE_SELF)
            wall = time.perf_counter() - start
        client_ms = 1e3 * (cpu1.ru_utime + cpu1.ru_stime - cpu0.ru_utime - cpu0.ru_stime)
        w = df["wall_s"].to_numpy(dtype=float)
        median, p90 = float(np.median(w)), float(np.percentile(w, 90))
        fixed = wall - w.sum() / n
        proj = " / ".join(f"{1e5 * median / k / 3600:.2f}" for k in (2, 16, 64, 256))
        print(
            f"| {n} | {wall:.1f} | {len(df) / wall:.2f} | {median:.3f} | {p90:.3f} | "
            f"{fixed:.1f} | {client_ms / 1e3:.1f} | {proj} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
