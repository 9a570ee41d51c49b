"""ROS 2 nodes: the lockstep closed loop's rate and the real-time mode's command round trip.

Runs ``flexjoint ros-sim`` and ``flexjoint ros-control`` as two processes on the
loopback (a domain of their own) and reads the simulator's run log:

* lockstep: ticks per second of wall time from tick 0 to the last tick
  (``metadata["ticks_per_second"]``);
* real time, at each real-time factor of ``--factors``: the command round trip
  (a tick's ``joint_states`` published -> the next command received), median
  and p99, and the ticks the simulator fell behind wall time;
* the controller's step time (median, p99) that ``ros-control`` prints.

Usage::

    python benchmarks/bench_ros.py [--scenario iris-known] [--seconds 2] [--realtime-seconds 4]
        [--factors 1 0.25] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import flexjoint as fj

ROOT = Path(__file__).resolve().parents[1]


def _pair(
    folder: Path, domain: int, options: list[str], sim_options: list[str]
) -> tuple[fj.RunLog, str]:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    cmd = [sys.executable, "-m", "flexjoint.cli"]
    common = [*options, "--domain-id", str(domain)]
    out = folder / f"sim-{domain}.npz"
    print(
        f"ros-sim / ros-control {' '.join(options)} (domain {domain})", file=sys.stderr, flush=True
    )
    with (folder / "ctl.txt").open("w") as ctl_out:
        ctl = subprocess.Popen(
            [*cmd, "ros-control", *common, "--report-every", "0"],
            stdout=ctl_out,
            stderr=subprocess.STDOUT,
            env=env,
        )
        try:
            sim = subprocess.run(
                [
                    *cmd,
                    "ros-sim",
                    *common,
                    *sim_options,
                    "--start-timeout",
                    "120",
                    "--out",
                    str(out),
                ],
                capture_output=True,
                text=True,
                env=env,
                timeout=600,
            )
        finally:
            ctl.send_signal(signal.SIGINT)
            try:
                ctl.wait(timeout=20)
            except subprocess.TimeoutExpired:
                ctl.kill()
                ctl.wait()
    if not out.exists():
        raise SystemExit(f"ros-sim failed ({sim.returncode}):\n{sim.stdout}\n{sim.stderr}")
    return fj.RunLog.load(out), (folder / "ctl.txt").read_text()


def _step_time(text: str) -> dict[str, float] | None:
    found = re.findall(r"step time: median ([\d.]+) us, p99 ([\d.]+) us over (\d+)", text)
    if not found:
        return None
    median, p99, count = found[-1]
    return {"median_us": float(median), "p99_us": float(p99), "count": int(count)}


def _realtime(log: fj.RunLog, ctl: str) -> dict:
    lat = log.metadata["command_latency"]
    return {
        "status": log.metadata["status"],
        "ticks": len(log),
        "commands": lat["count"],
        "round_trip_median_ms": None if lat["median"] is None else 1e3 * lat["median"],
        "round_trip_p99_ms": None if lat["p99"] is None else 1e3 * lat["p99"],
        "ticks_behind": log.metadata["ticks_behind"],
        "controller_step": _step_time(ctl),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default="iris-known")
    parser.add_argument("--seconds", type=float, default=2.0, help="lockstep simulated time [s]")
    parser.add_argument(
        "--realtime-seconds", type=float, default=4.0, help="wall time of each real-time run [s]"
    )
    parser.add_argument(
        "--factors", type=float, nargs="+", default=[1.0, 0.25], help="real-time factors"
    )
    parser.add_argument("--domain-id", type=int, default=90)
    parser.add_argument("--json", default=None, help="write the numbers here")
    args = parser.parse_args()
    base = ["--scenario", args.scenario]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        lock, lock_ctl = _pair(
            folder,
            args.domain_id,
            [*base, "--duration", str(args.seconds)],
            [],
        )
        real = {
            factor: _pair(
                folder,
                args.domain_id + 1 + i,
                [*base, "--duration", str(args.realtime_seconds * factor)],
                ["--mode", "realtime", "--real-time-factor", str(factor)],
            )
            for i, factor in enumerate(args.factors)
        }
    result = {
        "scenario": args.scenario,
        "joints": len(lock.metadata["joint_names"]),
        "control_period_s": lock.metadata["control_period"],
        "lockstep": {
            "ticks": len(lock),
            "wall_time_s": lock.metadata["wall_time"],
            "ticks_per_second": lock.metadata["ticks_per_second"],
            "round_trip_median_ms": 1e3 * lock.metadata["command_latency"]["median"],
            "controller_step": _step_time(lock_ctl),
        },
        "realtime": {str(f): _realtime(log, text) for f, (log, text) in real.items()},
        "load_average_1min": os.getloadavg()[0],
        "flexjoint_version": fj.__version__,
    }
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        fj.files.write_text(args.json, text + "\n")


if __name__ == "__main__":
    main()
