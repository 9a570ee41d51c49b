"""The ``flexjoint ros-sim`` and ``flexjoint ros-control`` commands (docs/ros.md).

Both take the run options of ``flexjoint simulate`` (or ``--description
FILE.json``), ``--domain-id`` and, after ``--ros-args``, ROS's own arguments.
Everything is checked and built before ROS starts: bad input exits with 2, and
without the ROS wheels the command says how to install them (exit 2).
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from flexjoint.ros.description import RunDescription, defaults
from flexjoint.ros.environment import DOMAIN_MAX, check_domain, configure, require_rclpy
from flexjoint.ros.errors import RosError
from flexjoint.ros.sim_checks import check_settings
from flexjoint.scenarios.run_options import add_run_arguments

#: Output options checked before the commands run (``flexjoint.cli.OUTPUTS``).
OUTPUTS: dict[str, tuple[tuple[str, bool], ...]] = {
    "ros-sim": (("out", False), ("save_description", False)),
    "ros-control": (("save_description", False),),
}


def _common(p: argparse.ArgumentParser) -> None:
    add_run_arguments(p, required=False)
    p.add_argument(
        "--description", default=None, metavar="FILE.json", help="the run options as JSON"
    )
    p.add_argument(
        "--save-description", default=None, metavar="FILE.json", help="write the run options"
    )
    p.add_argument(
        "--domain-id",
        type=int,
        default=None,
        help=f"ROS_DOMAIN_ID, 0..{DOMAIN_MAX} (default: the environment's, else 0); discovery "
        "stays on this machine unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise",
    )
    p.add_argument(
        "--ros-args",
        nargs=argparse.REMAINDER,
        default=[],
        help="the rest goes to ROS (e.g. --ros-args -r __ns:=/arm)",
    )


def add_ros_parsers(sub: Any) -> None:
    """Add ``ros-sim`` and ``ros-control`` to the ``flexjoint`` subparsers."""
    p = sub.add_parser("ros-sim", help="a flexible arm on its surface as a ROS 2 node")
    _common(p)
    p.add_argument(
        "--mode",
        choices=("lockstep", "realtime"),
        default="lockstep",
        help="lockstep: one period per command received (deterministic); realtime: wall "
        "clock, commands held",
    )
    p.add_argument(
        "--hold-timeout",
        type=float,
        default=1.0,
        help="warn after this long without a command [s] (default 1)",
    )
    p.add_argument(
        "--real-time-factor",
        type=float,
        default=1.0,
        help="realtime: simulated seconds per wall second (default 1; 0.25 runs 4x slower)",
    )
    p.add_argument(
        "--start-timeout",
        type=float,
        default=None,
        help="give up (exit 1) when no controller connects within this long [s] (default: wait)",
    )
    p.add_argument("--out", default=None, help="save the simulated ticks as a run log (.npz)")
    p.set_defaults(func=run_sim)

    p = sub.add_parser("ros-control", help="a flexjoint controller as a ROS 2 node")
    _common(p)
    p.add_argument(
        "--idle-timeout",
        type=float,
        default=None,
        help="stop when no tick arrives for this long [s] (exit 0 after a tick, else 1; default: "
        "run until stopped)",
    )
    p.add_argument(
        "--report-every",
        type=float,
        default=5.0,
        help="log the step time every this many seconds (0: only at the end)",
    )
    p.set_defaults(func=run_control)


def _prepare(args: argparse.Namespace) -> tuple[Any, RunDescription]:
    """The rclpy module (or the install hint) and the run's description, before ROS starts."""
    rclpy = require_rclpy()
    if args.domain_id is not None:
        check_domain(args.domain_id)
    description = RunDescription.from_args(args)
    if args.save_description:
        print(f"description: {description.save(args.save_description)}", flush=True)
    return rclpy, description


@contextmanager
def _ros(rclpy: Any, args: argparse.Namespace) -> Iterator[None]:
    """ROS started with ``--ros-args``; SIGTERM stops like Ctrl-C; shut down after."""
    from rclpy.signals import SignalHandlerOptions

    settings = configure(args.domain_id)
    print(", ".join(f"{k}={v}" for k, v in settings.items()), flush=True)
    try:
        rclpy.init(
            args=["flexjoint", "--ros-args", *args.ros_args] if args.ros_args else None,
            domain_id=args.domain_id,
            signal_handler_options=SignalHandlerOptions.NO,
        )
    except Exception as exc:  # rclpy's RCLError family: bad --ros-args, no middleware
        raise RosError(
            f"ROS 2 could not start with --ros-args {args.ros_args}: {' '.join(str(exc).split())}"
        ) from None
    previous = signal.signal(signal.SIGTERM, _interrupt)  # after init, which resets it
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        if rclpy.ok():
            rclpy.shutdown()


def _spin(node: Any, stop: Callable[[], bool]) -> None:
    """Run ``node``'s callbacks until ``stop()`` (one executor for the whole run)."""
    from rclpy.experimental import EventsExecutor

    executor = EventsExecutor()
    executor.add_node(node)
    try:
        while not stop():
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.remove_node(node)
        executor.shutdown()


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def run_sim(args: argparse.Namespace) -> int:
    """``flexjoint ros-sim``: run the simulator node until its duration is simulated."""
    rclpy, description = _prepare(args)
    built = description.build()
    options = description.options
    check_settings(
        built,
        args.mode,
        args.hold_timeout,
        args.start_timeout,
        options["max_step"],
        real_time_factor=args.real_time_factor,
    )
    with _ros(rclpy, args):
        from flexjoint.ros.sim_node import SimNode

        node = SimNode(
            built,
            mode=args.mode,
            integrator=description.options["integrator"],
            max_step=description.options["max_step"],
            rtol=description.options.get("rtol"),
            atol=description.options.get("atol"),
            hold_timeout=args.hold_timeout,
            start_timeout=args.start_timeout,
            real_time_factor=args.real_time_factor,
        )
        node.metadata["ros_description"] = dict(description.options)
        status = "interrupted"
        try:
            _spin(node, lambda: node.done)
            status = "failed" if node.failure else "completed"
        finally:
            log = node.runlog(status)
            lat = log.metadata["command_latency"]
            if lat["count"]:
                print(
                    f"command round trip: median {1e3 * lat['median']:.3f} ms, p99 "
                    f"{1e3 * lat['p99']:.3f} ms over {lat['count']} commands",
                    flush=True,
                )
            print(
                f"{log.metadata['status']}: {len(log)} ticks, {node.refused} command(s) "
                f"refused, {node.behind} tick(s) behind",
                flush=True,
            )
            if args.out:
                print(f"run log: {log.save(args.out)}", flush=True)
            node.destroy_node()
    if node.failure:
        print(f"flexjoint: error: {node.failure}", file=sys.stderr)
    return 0 if log.metadata["status"] == "completed" else 1


def run_control(args: argparse.Namespace) -> int:
    """``flexjoint ros-control``: run the controller node until stopped (Ctrl-C, SIGTERM)."""
    rclpy, description = _prepare(args)
    if not 0 <= args.report_every <= 1e6:  # a ROS timer's period is whole nanoseconds
        raise RosError(f"--report-every must be in 0..1e6 [s], got {args.report_every!r}")
    idle = args.idle_timeout
    if idle is not None and not (idle > 0 and math.isfinite(idle)):
        raise RosError(f"--idle-timeout must be finite and > 0 [s], got {idle!r}")
    with _ros(rclpy, args):
        from flexjoint.ros.control_node import ControlNode

        node = ControlNode(description.parameters(), report_every=args.report_every)
        description = description.with_parameters(node.parameter_values)
        built = description.build()  # its controller: own model, reset by start
        base = defaults()
        chosen = {k: v for k, v in description.options.items() if v != base[k]}
        node.get_logger().info(f"controller {type(built.controller).__name__} of {chosen}")
        node.start(built.controller, built.plant.robot.flexible_index)
        try:
            _spin(node, lambda: node.failed or not rclpy.ok() or node.idle(idle))
        finally:
            st = node.step_times()
            if st["count"]:
                print(
                    f"step time: median {1e6 * st['median']:.1f} us, p99 "
                    f"{1e6 * st['p99']:.1f} us over {st['count']} steps",
                    flush=True,
                )
            node.destroy_node()
    if node.failed or not node.steps:
        if not node.failed:
            print(
                f"flexjoint: error: no tick arrived within --idle-timeout {idle} s", file=sys.stderr
            )
        return 1
    return 0


__all__ = ["OUTPUTS", "add_ros_parsers", "run_control", "run_sim"]
