"""The sweep commands: ``sweep``, ``sweep-report``, ``sweep-export``, ``sweep-rerun``.

``flexjoint sweep SWEEP.toml --out RESULTS.db [--workers N] [--scheduler ADDRESS]
[--dry-run] [--fresh]`` runs a sweep (``--example`` prints a spec);
``flexjoint sweep-report RESULTS.db --out DIR [--heatmap A,B]`` writes its
figures and worst runs; ``flexjoint sweep-export RESULTS.db --csv OUT.csv
[--parquet OUT.parquet]`` exports the runs; ``flexjoint sweep-rerun RESULTS.db
RUN_ID [--out RUN.npz]`` reruns one run alone.
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path
from typing import Any

from flexjoint.files import write_text
from flexjoint.sweeps.errors import SweepError, SweepStoreError
from flexjoint.sweeps.spec import MAX_RUNS


def _cmd_sweep(args: argparse.Namespace) -> int:
    from flexjoint.sweeps.probe import check_timeout
    from flexjoint.sweeps.report import status_counts
    from flexjoint.sweeps.runner import pending, run_sweep
    from flexjoint.sweeps.spec import EXAMPLE_TOML, load_spec
    from flexjoint.sweeps.validate import check_spec_parameters

    if args.example:
        print(EXAMPLE_TOML, end="")
        return 0
    if args.spec is None:
        raise SweepError("give a sweep spec (SWEEP.toml), or --example to print one")
    check_count(args.show, "--show", 0)
    check_timeout(args.timeout)
    spec = load_spec(args.spec)
    if args.dry_run:
        total = spec.check_size(args.max_runs)  # counted, not made
        check_spec_parameters(spec)
        if args.out:
            todo, done = pending(spec, args.out, args.fresh, args.max_runs)
            left = len(todo)
        else:
            left, done = total, 0
        print(f"{total} runs ({left} to do, {done} already in {args.out or 'no db'})")
        for r in itertools.islice(spec.iter_runs(), args.show):
            print(f"  {r.index:5d} {r.run_id} {r.scenario} {json.dumps(r.params)}")
        if total > args.show:
            print(f"  ... ({total - args.show} more)")
        return 0
    if args.out is None:
        raise SweepError("give --out RESULTS.db (the SQLite file of the results)")
    todo, done = pending(spec, args.out, args.fresh, args.max_runs)
    print(f"{spec.size()} runs: {len(todo)} to do, {done} already in {args.out}", flush=True)
    df = run_sweep(
        spec,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        fresh=args.fresh,
        progress=not args.no_progress,
        timeout=args.timeout,
        max_runs=args.max_runs,
    )
    for row in status_counts(df).itertuples():
        print(f"  {row.scenario}: {row.runs} {row.kind}")
    print(f"results: {args.out} ({len(df)} runs; `flexjoint sweep-report {args.out} --out DIR`)")
    return 0


def check_count(value: int, option: str, low: int) -> int:
    """A count option (``--show``, ``--worst``) in [``low``, 10^9], or a :class:`SweepError`."""
    if not low <= value <= 10**9:
        raise SweepError(f"{option} must be a whole number >= {low} (and <= 10^9), got {value}")
    return value


def _cmd_report(args: argparse.Namespace) -> int:
    from flexjoint.sweeps.report import write_report

    check_count(args.worst, "--worst", 0)
    heatmap = args.heatmap.split(",") if args.heatmap else None
    for path in write_report(args.db, args.out, heatmap, args.worst):
        print(f"wrote {path}")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from flexjoint.sweeps.store import read_runs

    if not (args.csv or args.parquet):
        raise SweepError("give --csv OUT.csv and/or --parquet OUT.parquet")
    df = read_runs(args.db)
    if args.csv:
        print(f"wrote {write_text(args.csv, df.to_csv(index=False))}")
    if args.parquet:
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise SweepError(
                "--parquet needs pyarrow (pip install pyarrow); --csv works without"
            ) from None
        from flexjoint.files import write_with

        print(f"wrote {write_with(args.parquet, lambda fh: df.to_parquet(fh, index=False))}")
    return 0


def _cmd_rerun(args: argparse.Namespace) -> int:
    import sqlite3

    from flexjoint.analysis.metrics import markdown_table, run_metrics
    from flexjoint.sweeps.execute import simulate_run
    from flexjoint.sweeps.spec import parse_spec_dict
    from flexjoint.sweeps.store import connect_readonly, damaged, read_meta

    meta = read_meta(args.db)
    if meta is None:
        raise SweepError(f"{args.db!r} is not a sweep database (missing or empty)")
    spec = parse_spec_dict(json.loads(meta["spec"]))
    con = connect_readonly(args.db)
    try:
        row = con.execute(
            "SELECT scenario, params FROM runs WHERE run_id = ?", (args.run_id,)
        ).fetchone()
    except sqlite3.DatabaseError as exc:
        raise SweepStoreError(damaged(Path(args.db), "runs", exc)) from None
    finally:
        con.close()
    if row is None:
        known = {r.run_id: r for r in spec.runs()}
        if args.run_id not in known:
            raise SweepError(f"no run {args.run_id!r} in {args.db!r} nor in its spec")
        scenario, params = known[args.run_id].scenario, known[args.run_id].params
    else:
        scenario, params = row[0], json.loads(row[1])
    print(f"{scenario}, {spec.duration:g} s, parameters {json.dumps(params)}", flush=True)
    log = simulate_run(scenario, spec.duration, params)
    m = run_metrics(log, spec.settle)
    log.metadata.update(run_status=m.status, settle=m.settle)
    if args.out:
        print(f"run log: {log.save(args.out)}")
    print(markdown_table([m]), end="")
    print(f"status: {m.status} ({m.reason})")
    return 0


def add_sweep_parsers(subparsers: Any) -> None:
    """Add ``sweep``, ``sweep-report``, ``sweep-export``, ``sweep-rerun`` to ``subparsers``."""
    p = subparsers.add_parser("sweep", help="run a parameter sweep (docs/sweeps.md)")
    p.add_argument("spec", nargs="?", default=None, metavar="SWEEP.toml", help="the sweep spec")
    p.add_argument("--out", default=None, metavar="RESULTS.db", help="SQLite file of the results")
    p.add_argument("--workers", type=int, default=None, help="local worker processes (CPUs)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="tcp://HOST:PORT")
    p.add_argument("--timeout", type=float, default=10.0, help="seconds to reach --scheduler")
    p.add_argument(
        "--max-runs",
        type=int,
        default=None,
        metavar="N",
        help=f"refuse a spec of more runs than this (default {MAX_RUNS})",
    )
    p.add_argument("--dry-run", action="store_true", help="print the runs, run nothing")
    p.add_argument("--show", type=int, default=5, help="parameter sets --dry-run prints")
    p.add_argument("--fresh", action="store_true", help="discard the database's runs first")
    p.add_argument("--example", action="store_true", help="print an example spec (16 runs)")
    p.add_argument("--no-progress", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_sweep)

    p = subparsers.add_parser("sweep-report", help="figures and worst runs of a sweep")
    p.add_argument("db", metavar="RESULTS.db")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--heatmap", default=None, metavar="A,B", help="two axes for a heatmap")
    p.add_argument("--worst", type=int, default=10, help="how many worst runs to list")
    p.set_defaults(func=_cmd_report)

    p = subparsers.add_parser("sweep-export", help="export a sweep's runs (CSV, Parquet)")
    p.add_argument("db", metavar="RESULTS.db")
    p.add_argument("--csv", default=None, metavar="OUT.csv")
    p.add_argument("--parquet", default=None, metavar="OUT.parquet", help="needs pyarrow")
    p.set_defaults(func=_cmd_export)

    p = subparsers.add_parser("sweep-rerun", help="rerun one run of a sweep alone")
    p.add_argument("db", metavar="RESULTS.db")
    p.add_argument("run_id", metavar="RUN_ID")
    p.add_argument("--out", default=None, metavar="RUN.npz", help="save the run log")
    p.set_defaults(func=_cmd_rerun)


#: Output options per command (``flexjoint.cli.OUTPUTS`` style): (option, is a folder).
OUTPUTS: dict[str, tuple[tuple[str, bool], ...]] = {
    "sweep": (("out", False),),
    "sweep-report": (("out", True),),
    "sweep-export": (("csv", False), ("parquet", False)),
    "sweep-rerun": (("out", False),),
}

__all__ = ["OUTPUTS", "add_sweep_parsers", "check_count"]
