"""Controller step time vs the Pinocchio floor, simulation speed, scaling (issue 5).

A thin wrapper around :mod:`flexjoint.bench`; same options as ``flexjoint bench``::

    /work/venv/bin/python benchmarks/bench_controllers.py            # full run (minutes)
    /work/venv/bin/python benchmarks/bench_controllers.py --quick    # seconds
    /work/venv/bin/python benchmarks/bench_controllers.py --json bench.json --plot scaling.png
"""

from __future__ import annotations

import argparse
import sys

from flexjoint.bench import add_bench_parser, run_bench


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` like ``flexjoint bench`` and run the benchmarks."""
    parser = argparse.ArgumentParser(prog="bench_controllers")
    sub = parser.add_subparsers(dest="command")
    add_bench_parser(sub)
    args = parser.parse_args(["bench", *(sys.argv[1:] if argv is None else argv)])
    return run_bench(args)


if __name__ == "__main__":
    sys.exit(main())
