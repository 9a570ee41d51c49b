"""What the realistic sensors cost: noisy / clean wall time of IRIS runs (issue 13: <= 1.2).

    python benchmarks/bench_sensors.py [--seconds 10] [--repeats 5] [--backend auto|python]

Prints one line per scenario: median wall time per tick clean and with sensors, and
the ratio (medians of interleaved runs, so both see the same machine load).
"""

from __future__ import annotations

import argparse

from flexjoint.benchmarking.sensing import bench_sensors


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=10.0, help="simulated time per run [s]")
    p.add_argument("--repeats", type=int, default=5, help="runs of each kind")
    p.add_argument("--backend", default="auto", choices=("auto", "native", "python"))
    args = p.parse_args()
    for row in bench_sensors(args.seconds, args.repeats, backend=args.backend):
        print(
            f"{row['controller']:24s} {row['backend']:6s} clean {row['clean_us']:7.1f} us/tick  "
            f"sensors {row['median_us']:7.1f} us/tick  ratio {row['ratio']:.3f}  ({row['status']})"
        )


if __name__ == "__main__":
    main()
