"""The ``flexjoint`` command: scenarios, simulate, reproduce, replay, plot, bench, sweep.

Every output path is checked before anything runs; errors print one line
(``flexjoint: error: ...``) and exit with 2 for bad input (usage, names, paths,
files) or 1 when a run failed after it started. A run stopped by an error or
Ctrl-C saves what it computed to ``--out`` and says so (exit 1, or 130 for
Ctrl-C).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from flexjoint._version import __version__
from flexjoint.exceptions import FlexJointError, SimulationInterrupted
from flexjoint.files import FileWriteError, check_output
from flexjoint.model.assumptions import said_assumptions


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from flexjoint.scenarios import SCENARIOS

    width = max(len(n) for n in SCENARIOS)
    for name, s in SCENARIOS.items():
        fig = f" [{s.figure}]" if s.figure else ""
        print(f"{name:<{width}}  {s.duration:4.1f} s  {s.description}{fig}")
    return 0


def _run(
    name: str,
    duration: float | None,
    *,
    progress: bool | None,
    on_tick=None,
    integrator: str = "auto",
    max_step: float | None = None,
    tolerances: dict[str, Any] | None = None,
    builder_options=None,
    built=None,
):
    from flexjoint.loop.simulation import simulate
    from flexjoint.scenarios import build

    if built is None:
        built = build(name, duration, **(builder_options or {}))
    tick = on_tick(built.plant) if callable(on_tick) else None
    start = time.perf_counter()
    log = simulate(
        built.plant,
        built.controller,
        built.x0,
        built.duration,
        integrator=integrator,
        max_step=max_step,
        **(tolerances or {}),
        progress=progress,
        metadata=built.metadata,
        on_tick=tick,
        raise_on_divergence=False,
        sensors=built.sensors,
    )
    log.metadata["wall_time"] = time.perf_counter() - start
    return log


def _cmd_simulate(args: argparse.Namespace) -> int:
    from flexjoint.analysis.metrics import markdown_table, run_metrics
    from flexjoint.analysis.status import DEFAULT_SETTLE, check_settle

    if args.settle is not None:
        check_settle(args.settle)  # before the run
    from flexjoint.scenarios.run_options import built_from_args, run_tolerances

    built = built_from_args(args)  # bad input: a FlexJointError before the run (exit 2)

    live = None
    views: list = []
    if getattr(args, "viz", False):
        from flexjoint.viewer.cli import make_live_callback

        def live(plant: Any) -> Any:
            views.append(make_live_callback(args, plant))
            return views[-1]

    try:
        log = _run(
            args.scenario,
            args.duration,
            progress=None,
            on_tick=live,
            integrator=args.integrator,
            max_step=args.max_step,
            tolerances=run_tolerances(args),
            built=built,
        )
    except (FlexJointError, SimulationInterrupted) as exc:
        _save_partial(exc, Path(args.out) if args.out else None)
        raise
    if args.settle is not None:
        settle = args.settle
    else:  # the scenarios' 3 s, or the any-arm run's own window
        settle = built.metadata["settle"] if args.robot is not None else DEFAULT_SETTLE
    metrics = run_metrics(log, settle)
    log.metadata.update(run_status=metrics.status, settle=metrics.settle)
    if args.out:
        print(f"run log: {log.save(args.out)}")
    if args.plot:
        from flexjoint.analysis.plots import plot_parameters, plot_response

        folder = Path(args.plot)
        stem = args.scenario or str(log.metadata["scenario"]).replace(":", "-")
        print(f"figure: {plot_response(log, folder / f'{stem}.png')}")
        p = plot_parameters(log, folder / f"{stem}_parameters.png")
        if p:
            print(f"figure: {p}")
    print(markdown_table([metrics]), end="")
    print(f"status: {metrics.status} ({metrics.reason})")
    print(f"wall time {log.metadata['wall_time']:.2f} s for {log.t[-1]:.2f} s simulated")
    if views:
        from flexjoint.viewer.cli import finish_live

        finish_live(views[-1])
    return 0


FIGURE_FILES = {
    "iris-known": "fig3_iris-known",
    "iris-adaptive-robust": "fig4_iris-adaptive-robust",
    "iris-adaptive-robust-single": "fig4b_iris-adaptive-robust-single",
    "iris-nonadaptive": "fig6_iris-nonadaptive",
    "iris-rigid-link": "fig7_iris-rigid-link",
    "iris-rigid-rotor": "fig8_iris-rigid-rotor",
}


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from flexjoint.analysis.metrics import run_metrics, write_metrics
    from flexjoint.analysis.plots import plot_parameters, plot_response
    from flexjoint.analysis.status import check_settle
    from flexjoint.scenarios import IRIS_SCENARIOS

    check_settle(args.settle)  # before the runs

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names = args.only or list(IRIS_SCENARIOS)
    rows = []
    for name in names:
        print(f"== {name}", flush=True)
        try:
            # the paper's RK4 at 1e-4 s (docs/integrators.md): its metrics stay the paper's
            log = _run(name, args.duration, progress=None, integrator="rk4", max_step=1e-4)
        except (FlexJointError, SimulationInterrupted) as exc:
            _save_partial(exc, out / f"{name}.npz")
            raise
        stem = FIGURE_FILES.get(name, name)
        m = run_metrics(log, args.settle)
        log.metadata.update(run_status=m.status, settle=m.settle)
        log.save(out / f"{name}.npz")
        plot_response(log, out / f"{stem}.png")
        if name == "iris-adaptive-robust":
            plot_parameters(log, out / "fig5_iris-adaptive-robust_parameters.png")
        elif "P_hat" in log.extras:
            plot_parameters(log, out / f"{stem}_parameters.png")
        if not args.no_html:
            try:
                from flexjoint.viewer import write_replay_html

                write_replay_html(log, out / f"{name}.html")
            except FlexJointError as exc:
                print(f"   (no HTML replay: {exc})")
        rows.append(m)
        print(
            f"   {m.status}; max|q-q_d| after {m.settle:g} s = {m.max_tracking_error:.3g} rad, "
            f"max|lambda-lambda_d| = {m.max_force_error:.3g}, max|u| = {m.max_input:.3g} N m, "
            f"wall {log.metadata['wall_time']:.1f} s",
            flush=True,
        )
    md, js = write_metrics(rows, out)
    print(md.read_text(), end="")
    print(f"figures, run logs and replays in {out.resolve()}; metrics in {md.name}, {js.name}")
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from flexjoint.analysis.plots import plot_runs

    # every run log is loaded (bad paths refused) before any figure is drawn
    for path in plot_runs(args.runs, args.labels, args.out):
        print(f"figure: {path}")
    return 0


def _save_partial(exc: BaseException, path: Path | None) -> None:
    """Save the partial log a stopped run carries (if any) to ``path`` and say so."""
    log = getattr(exc, "log", None)
    if log is None:
        return
    stop = getattr(exc, "time", None)
    at = f" at t = {stop:.3f} s" if stop is not None else ""
    if path is None:
        print(f"flexjoint: the run stopped{at} after {len(log)} ticks (no --out to save them)")
        return
    try:
        log.save(path)
    except FlexJointError as err:
        print(f"flexjoint: the partial run log could not be saved: {err}", file=sys.stderr)
        return
    print(f"partial run log ({len(log)} ticks, {log.status}{at}): {path}", flush=True)


#: Output options per command, checked before the command runs: (option, is a folder).
OUTPUTS: dict[str, tuple[tuple[str, bool], ...]] = {
    "simulate": (("out", False), ("plot", True)),
    "reproduce": (("out", True),),
    "replay": (("html", False),),
    "plot": (("out", True),),
    "bench": (("json", False), ("plot", False)),
    "arms": (("out", False),),
}


def check_outputs(args: argparse.Namespace) -> None:
    """Check every output path of the parsed command (see :data:`OUTPUTS`) before it runs.

    Raises
    ------
    FileWriteError
        Naming the option, the path and why it cannot be written.
    """
    for option, folder in OUTPUTS.get(str(getattr(args, "command", "")), ()):
        value = getattr(args, option, None)
        if value is not None:
            check_output(value, folder=folder, what=f"--{option.replace('_', '-')}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``flexjoint`` command."""
    parser = argparse.ArgumentParser(
        prog="flexjoint", description="Flexible-joint robots in constrained motion."
    )
    parser.add_argument("--version", action="version", version=f"flexjoint {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("scenarios", help="list the named scenarios")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("simulate", help="run one scenario, or any arm's tool on a surface")
    from flexjoint.scenarios.run_options import add_run_arguments

    add_run_arguments(p)
    p.add_argument("--out", default=None, help="save the run log (.npz)")
    p.add_argument("--plot", default=None, help="write figures into this folder")
    p.add_argument(
        "--settle",
        type=float,
        default=None,
        help="start of the settle window [s]: errors and status are judged after it (default 3; "
        "with --robot 5/6 of the run)",
    )
    try:
        from flexjoint.viewer.cli import add_viz_arguments

        add_viz_arguments(p)
    except ImportError:  # the viewer is optional at import time
        pass
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("reproduce", help="the paper's Section 4 on IRIS: figures and metrics")
    p.add_argument("--out", default="results", help="output folder (default: results)")
    p.add_argument("--only", nargs="+", default=None, help="run only these scenarios")
    p.add_argument("--duration", type=float, default=None, help="override every duration [s]")
    p.add_argument("--no-html", action="store_true", help="skip the HTML replays")
    p.add_argument(
        "--settle",
        type=float,
        default=3.0,
        help="start of the settle window [s]: errors and status are judged after it (default 3)",
    )
    p.set_defaults(func=_cmd_reproduce)

    try:
        from flexjoint.viewer.cli import add_replay_parser

        add_replay_parser(sub)
    except ImportError:
        pass
    p = sub.add_parser("plot", help="several runs side by side: errors, torques, tool paths")
    p.add_argument("runs", nargs="+", metavar="RUN.npz", help="run logs to compare")
    p.add_argument("--out", default="figures", help="output folder (default: figures)")
    p.add_argument(
        "--labels", nargs="+", default=None, help="one label per run (default: scenario or file)"
    )
    p.set_defaults(func=_cmd_plot)

    try:
        from flexjoint.benchmarking.command import add_bench_parser

        add_bench_parser(sub)
    except ImportError:
        pass
    from flexjoint.benchmarking.arms import add_arms_parser

    add_arms_parser(sub)

    from flexjoint.sweeps.command import OUTPUTS as SWEEP_OUTPUTS
    from flexjoint.sweeps.command import add_sweep_parsers

    add_sweep_parsers(sub)
    OUTPUTS.update(SWEEP_OUTPUTS)
    from flexjoint.ros.command import OUTPUTS as ROS_OUTPUTS
    from flexjoint.ros.command import add_ros_parsers

    add_ros_parsers(sub)  # the nodes import rclpy only when they run
    OUTPUTS.update(ROS_OUTPUTS)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``flexjoint`` console script.

    Returns the exit status: 0 success, 1 a run that failed after it started
    (its partial log saved to ``--out``), 2 bad input (argparse's usage errors
    too), 130 Ctrl-C. Set ``FLEXJOINT_TRACEBACK=1`` to see tracebacks of
    unexpected errors.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    with said_assumptions():  # each AssumptionWarning: one "assumed: ..." line
        return _main(args)


def _main(args: argparse.Namespace) -> int:
    try:
        check_outputs(args)
    except FileWriteError as exc:
        print(f"flexjoint: error: {exc}", file=sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except SimulationInterrupted as exc:
        print(f"flexjoint: {exc}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("flexjoint: interrupted", file=sys.stderr)
        return 130
    except FileWriteError as exc:  # after the run: its results could not be written
        print(f"flexjoint: error: {exc}", file=sys.stderr)
        return 1
    except FlexJointError as exc:
        print(f"flexjoint: error: {_one_line(exc)}", file=sys.stderr)
        return 1 if exc.log is not None else 2
    except OSError as exc:
        print(f"flexjoint: error: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:
        if os.environ.get("FLEXJOINT_TRACEBACK"):
            raise
        print(
            f"flexjoint: internal error: {type(exc).__name__}: {_one_line(exc)} (a bug: please "
            "report it; FLEXJOINT_TRACEBACK=1 shows the traceback)",
            file=sys.stderr,
        )
        return 1


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
