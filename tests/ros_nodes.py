"""Helpers of the ROS tests: domain ids, node processes, and a ROS peer inside the test.

Every node runs as ``python -m flexjoint.cli ros-...`` in its own process on the
loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``), each test in its own
domain; processes are stopped (SIGINT, then SIGKILL) in the fixtures' teardown.
"""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
# A domain per test; the start depends on the process so that two test runs on
# one machine are unlikely to share one.
_DOMAINS = itertools.count(1 + (os.getpid() * 7) % 60)


def require_ros() -> None:
    """Skip (with the reason) without the ROS wheels; fail under CI=true (they are a test extra)."""
    try:
        import rclpy  # noqa: F401
        import sensor_msgs.msg  # noqa: F401
    except ImportError as exc:
        reason = f"the ROS 2 wheels are not installed ({exc}): pip install 'flexjoint[ros]'"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason)
        pytest.skip(reason, allow_module_level=True)


def new_domain() -> int:
    """A ROS domain id (1..100) not used by another test of this run."""
    return 1 + (next(_DOMAINS) - 1) % 100


class NodeProcess:
    """One ``flexjoint ros-...`` command in its own process, its output in files."""

    def __init__(self, folder: Path, name: str, args: list[str]) -> None:
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        env["RCUTILS_LOGGING_BUFFERED_STREAM"] = "0"
        self.out_path, self.err_path = folder / f"{name}.out", folder / f"{name}.err"
        self._out, self._err = self.out_path.open("w"), self.err_path.open("w")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "flexjoint.cli", *args],
            stdout=self._out,
            stderr=self._err,
            env=env,
            cwd=folder,
        )

    @property
    def stdout(self) -> str:
        return self.out_path.read_text()

    @property
    def stderr(self) -> str:
        return self.err_path.read_text()

    def wait(self, timeout: float) -> int:
        """The exit status, or a test failure (with the output) after ``timeout`` [s]."""
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.stop()
            pytest.fail(f"timed out after {timeout} s:\n{self.stdout}\n{self.stderr}")

    def stop(self, sig: int = signal.SIGINT, timeout: float = 10.0) -> int:
        """Send ``sig``; SIGKILL if it is still running after ``timeout`` [s]."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=timeout)
        self._out.close()
        self._err.close()
        return self.proc.returncode

    def wait_for_text(self, text: str, timeout: float, stream: str = "stderr") -> None:
        """Wait until ``text`` appears in the output (a failure after ``timeout`` [s])."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if text in getattr(self, stream):
                return
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        pytest.fail(f"{text!r} not in the {stream} within {timeout} s:\n{self.stderr}")


@pytest.fixture
def nodes(tmp_path: Path):
    """``nodes(name, *args)`` starts a ``flexjoint`` command; all are stopped at teardown."""
    started: list[NodeProcess] = []

    def start(name: str, *args: str) -> NodeProcess:
        p = NodeProcess(tmp_path, name, list(args))
        started.append(p)
        return p

    yield start
    for p in started:
        p.stop(timeout=5.0)


class Peer:
    """A ROS node inside the test process (its own context and domain)."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("flexjoint_test_peer", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, done: Callable[[], Any], timeout: float) -> bool:
        """Run callbacks until ``done()`` is true (True) or ``timeout`` [s] passed (False)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if done():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return bool(done())

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


@pytest.fixture
def peer():
    """``peer(domain)`` makes a :class:`Peer`; closed at teardown."""
    made: list[Peer] = []

    def make(domain: int) -> Peer:
        made.append(Peer(domain))
        return made[-1]

    yield make
    for p in made:
        p.close()
