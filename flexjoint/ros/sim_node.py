"""``flexjoint ros-sim``: a flexible arm on its surface as a ROS 2 node (docs/ros.md).

Two modes:

* **lockstep**: the node publishes tick ``i`` and waits; each command received
  is applied for one control period, then tick ``i + 1`` is published. Nothing
  depends on wall time, so a run is deterministic: it equals
  :func:`~flexjoint.loop.simulation.simulate` of the same plant and controller.
  Without commands the simulation holds (a warning after ``hold_timeout``).
* **realtime**: a wall-clock timer advances the plant one period per period,
  the last accepted command held (zero-order hold); a warning when the
  simulation falls behind wall time or no command came for ``hold_timeout``.

A refused command (wrong length, a NaN) is logged as an error and replaced
by the last accepted one: the arm is held at its last command.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, String

from flexjoint.loop.options import SimulationOptions
from flexjoint.loop.runlog import RunLog
from flexjoint.model.sources import urdf_text
from flexjoint.plant.integrators import ATOL, RTOL
from flexjoint.plant.plant import Plant
from flexjoint.ros import messages as m
from flexjoint.ros.errors import RosError
from flexjoint.ros.sim_checks import check_settings
from flexjoint.ros.tick_log import TickLog
from flexjoint.scenarios.base import Built

#: Wall time [s] between a controller's topics matching and tick 0 (its other topics match too).
START_GRACE = 0.25


class SimNode(Node):
    """The simulator node.

    Parameters
    ----------
    built
        The run (its plant, start state and duration; its controller's period
        is the control period). The controller itself is not used here.
    mode
        ``"lockstep"`` or ``"realtime"``.
    integrator, max_step, rtol, atol
        How the plant is integrated over a period (as ``simulate``: ``"auto"`` is
        resolved once, from the start state, the way ``simulate`` resolves it; None:
        the defaults).
    hold_timeout
        Wall time [s] without a command before the node warns.
    start_timeout
        Wall time [s] to wait for a controller before giving up (None: for ever).
    real_time_factor
        Real time: simulated seconds per wall-clock second (1: real time; 0.25: a
        1 ms period every 4 ms of wall time).
    name
        The node's name.
    """

    def __init__(
        self,
        built: Built,
        *,
        mode: str = "lockstep",
        integrator: str = "auto",
        max_step: float | None = None,
        rtol: float | None = None,
        atol: float | None = None,
        hold_timeout: float = 1.0,
        start_timeout: float | None = None,
        real_time_factor: float = 1.0,
        name: str = "flexjoint_sim",
    ) -> None:
        check_settings(
            built, mode, hold_timeout, start_timeout, max_step, real_time_factor=real_time_factor
        )
        super().__init__(name)
        self.factor = real_time_factor
        self.start_timeout = start_timeout
        self.failure = ""  # why the run stopped early (no controller), else ""
        self._created = time.monotonic()
        plant: Plant = built.plant
        self.plant, self.mode = plant, mode
        self.period = float(built.controller.period)
        self.x = np.array(built.x0, dtype=float)
        # the integrator as simulate resolves it (docs/integrators.md), so both runs agree
        chosen = SimulationOptions(
            integrator=integrator,
            max_step=max_step,
            rtol=RTOL if rtol is None else rtol,
            atol=ATOL if atol is None else atol,
        ).resolved(plant, self.x, self.period)
        self.integrator, self.max_step = chosen.integrator, chosen.step
        self.rtol, self.atol = chosen.rtol, chosen.atol
        self.hold_timeout = hold_timeout
        self.ticks = max(1, round(built.duration / self.period))
        self.metadata: dict[str, Any] = dict(built.metadata)
        self.u = np.zeros(plant.n)  # the command held
        self.i = 0  # the tick published last (or to be published first)
        self.started = self.done = False
        self.refused = 0
        self.latencies: list[float] = []  # [s] tick published -> its command received
        self.behind = 0  # ticks the real-time mode could not keep up with
        self._published_at: float | None = None  # wall time of the unanswered tick
        self._last_command = time.monotonic()
        self._warned_hold = False
        self._ready_since: float | None = None
        self.log = TickLog(plant, self.ticks + 1, self.period)
        robot = plant.robot
        self.names = list(robot.joint_names)
        self.flexible_names = list(robot.flexible_joints)
        self._f, self._r = robot.flexible_index, robot.rigid_index
        fids = plant.system.frame_ids
        self.tool = robot.model.frames[fids[0]].name if len(fids) else "world"

        self._states = self.create_publisher(m.JointState, m.JOINT_STATES, m.TICK_QOS)
        self._rotors = self.create_publisher(m.JointState, m.ROTOR_STATES, m.TICK_QOS)
        self._a1 = self.create_publisher(Float64MultiArray, m.A1_TOPIC, m.TICK_QOS)
        self._wrench = self.create_publisher(m.WrenchStamped, m.WRENCH, m.TICK_QOS)
        self._clock_pub = self.create_publisher(m.Clock, m.CLOCK, m.TICK_QOS)
        self._urdf = self.create_publisher(String, m.ROBOT_DESCRIPTION, m.LATCHED_QOS)
        self.create_subscription(Float64MultiArray, m.COMMANDS, self._on_command, m.TICK_QOS)
        if robot.source is not None:
            self._urdf.publish(String(data=urdf_text(robot.source)))
        self._watch = self.create_timer(0.05, self._watchdog)
        self._timer: Any = None
        self.get_logger().info(
            f"{mode}: {self.metadata.get('scenario')} ({plant.n} joints {self.names}), "
            f"period {self.period:g} s, {self.ticks} ticks; waiting for subscribers on "
            f"{m.JOINT_STATES} and {m.A1_TOPIC} and a publisher on {m.COMMANDS}"
        )

    # ------------------------------------------------------------------ ticks
    def _publish(self) -> None:
        """Measure tick ``i`` (the command held), log it and publish its messages."""
        p, i, x, u = self.plant, self.i, self.x, self.u
        t = i * self.period
        meas = p.measure(t, x, u)
        self.log.state(i, x, meas)
        s = p.split(x)
        effort = np.zeros(p.n)
        effort[self._f] = meas.tau_s
        if len(self._r):
            effort[self._r] = p.joint_torque(x, u)[self._r]
        points = p.system.points(s.q)
        force, row = np.zeros(3), 0
        for c, X in zip(p.system.constraints, points, strict=True):
            force += c.gradient(X).T @ meas.lam[row : row + c.dim]
            row += c.dim
        applied = p.applied_torque(u)[self._f]
        self._clock_pub.publish(m.clock(t))
        self._rotors.publish(m.joint_state(t, self.flexible_names, s.qm, s.vm, applied))
        self._wrench.publish(m.wrench(t, self.tool, force))
        self._a1.publish(m.a1_array(t, meas.dtau_s, meas.lam, meas.dlam))
        self._published_at = time.perf_counter()
        self._states.publish(m.joint_state(t, self.names, s.q, s.v, effort))

    def _advance(self) -> None:
        """Apply the held command to tick ``i`` for one period; the run ends after the last tick."""
        self.log.command(self.i, self.u)
        if self.i == self.ticks:
            self.done = True
            self.get_logger().info(f"done: {self.ticks} ticks, t = {self.i * self.period:g} s")
            return
        self.x = self.plant.advance(
            self.x,
            self.u,
            self.period,
            method=self.integrator,
            max_step=self.max_step,
            rtol=self.rtol,
            atol=self.atol,
        )
        if not np.isfinite(self.x).all():
            self.done = True
            self.metadata["status"] = "diverged"
            self.get_logger().error(f"the plant state became non-finite at t = {self.time:g} s")
            return
        self.i += 1

    @property
    def time(self) -> float:
        """The simulated time [s] of the tick published last."""
        return self.i * self.period

    def _start(self) -> None:
        self.started = True
        self._wall_start = time.perf_counter()
        self._last_command = time.monotonic()
        self.get_logger().info("controller connected: starting")
        if self.mode == "lockstep":
            self._publish()
        else:
            self._t0 = time.monotonic()
            self._publish()
            self._timer = self.create_timer(self.period / self.factor, self._realtime_tick)

    # --------------------------------------------------------------- commands
    def _on_command(self, msg: Float64MultiArray) -> None:
        now = time.perf_counter()
        if not self.started or self.done:
            return
        try:
            self.u = m.check_command(msg.data, self.plant.n)
        except RosError as exc:
            self.refused += 1
            self.get_logger().error(
                f"{exc}; holding the last command {np.round(self.u, 6).tolist()} at "
                f"t = {self.time:g} s"
            )
        self._last_command, self._warned_hold = time.monotonic(), False
        if self._published_at is not None:
            self.latencies.append(now - self._published_at)
            self._published_at = None
        if self.mode == "lockstep":
            self._advance()
            if not self.done:
                self._publish()

    def _realtime_tick(self) -> None:
        if self.done:
            return
        due = math.floor((time.monotonic() - self._t0) * self.factor / self.period + 1e-9)
        if due <= self.i:
            return
        late = due - self.i - 1
        while self.i < due and not self.done:
            if self.i > self.log.rows - 1:
                self.log.state(self.i, self.x, self.plant.measure(self.time, self.x, self.u))
            self._advance()
        if late > 0:
            wall_period = self.period / self.factor
            self.behind += late
            self.get_logger().warning(
                f"behind wall clock by {late} period(s) ({late * wall_period * 1e3:.1f} ms) at "
                f"t = {self.time:g} s; the plant was advanced without publishing those ticks",
                throttle_duration_sec=1.0,
            )
        if not self.done:
            self._publish()

    def _watchdog(self) -> None:
        if self.done:
            return
        if not self.started:
            waited = time.monotonic() - self._created
            if self.start_timeout is not None and waited > self.start_timeout:
                self.done = True
                self.failure = (
                    f"no controller connected within --start-timeout {self.start_timeout:g} s "
                    f"(nothing subscribed to {m.JOINT_STATES} and {m.A1_TOPIC} and published "
                    f"on {m.COMMANDS} in ROS domain {self.context.get_domain_id()})"
                )
                return
            ready = (
                self._states.get_subscription_count() > 0
                and self._a1.get_subscription_count() > 0
                and self.count_publishers(m.COMMANDS) > 0
            )
            now = time.monotonic()
            if not ready:
                self._ready_since = None
            elif self._ready_since is None:
                self._ready_since = now
            elif now - self._ready_since >= START_GRACE:  # the peer's other topics match too
                self._start()
            return
        idle = time.monotonic() - self._last_command
        if idle > self.hold_timeout and not self._warned_hold:
            self._warned_hold = True
            if self.mode == "lockstep":
                what = "the simulation holds until a command arrives (lockstep)"
            else:
                what = f"holding the last command {np.round(self.u, 6).tolist()} (real time)"
            self.get_logger().warning(
                f"no command on {m.COMMANDS} for {idle:.1f} s at t = {self.time:g} s: {what}"
            )

    # ---------------------------------------------------------------- results
    def runlog(self, status: str) -> RunLog:
        """The ticks simulated so far as a run log (truth and commands; see :mod:`.tick_log`)."""
        lat = np.array(self.latencies)
        wall = time.perf_counter() - self._wall_start if self.started else 0.0
        meta = {
            **self.metadata,
            "status": self.metadata.get("status", status),
            "ros_mode": self.mode,
            "real_time_factor": self.factor,
            "control_period": self.period,
            "integrator": self.integrator,
            "max_step": self.max_step,
            "joint_names": self.names,
            "commands_refused": self.refused,
            "ticks_behind": self.behind,
            "wall_time": wall,  # [s] from tick 0 to now
            "ticks_per_second": (self.i + 1) / wall if wall > 0 else None,
            "command_latency": {
                "count": int(lat.size),
                "median": float(np.median(lat)) if lat.size else None,
                "p99": float(np.percentile(lat, 99)) if lat.size else None,
            },
        }
        return self.log.runlog(meta)


__all__ = ["SimNode"]
