"""``flexjoint ros-control``: a flexjoint controller as a ROS 2 node (docs/ros.md).

The node reads one tick's ``joint_states`` (``q``, ``q'``, ``tau_s`` as effort),
``flexjoint/a1`` (``t``, ``tau_s'``, ``lambda``, ``lambda'``) and, for a
controller fed rotor angles, ``rotor_states``; it pairs them by their time
stamp, runs one controller step on that :class:`~flexjoint.plant.measurement.Measurement`
(nothing else: the A1 signals) and publishes the torque on
``effort_controller/commands``. Each stamp is stepped once. The step time is
measured and reported (a log line every ``report_every`` seconds, and
:meth:`ControlNode.step_times` at the end).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from flexjoint.controllers.base import Controller
from flexjoint.exceptions import FlexJointError
from flexjoint.ros import messages as m


class ControlNode(Node):
    """The controller node.

    It declares ``parameters`` (the run options, read only) first, so that
    ``--ros-args -p name:=value`` or ``--params-file`` override them
    (:attr:`parameter_values`); :meth:`start` then attaches the controller built
    from them and subscribes.

    Parameters
    ----------
    parameters
        ROS parameter names and default values (``RunDescription.parameters()``).
    report_every
        Wall time [s] between step-time log lines (0: none).
    name
        The node's name.
    """

    def __init__(
        self,
        parameters: Mapping[str, Any],
        *,
        report_every: float = 5.0,
        name: str = "flexjoint_control",
    ) -> None:
        super().__init__(name)
        read_only = ParameterDescriptor(read_only=True, description="a run option (docs/ros.md)")
        self.parameter_values = {
            k: self.declare_parameter(k, v, read_only).value for k, v in parameters.items()
        }
        self.rotor = self.failed = False
        self._parts: dict[int, dict[str, Any]] = {}
        self._last = -1  # the stamp stepped last [ns]
        self.steps: list[float] = []  # [s] each controller step
        self.report_every = report_every
        self._last_tick = time.monotonic()

    def start(self, controller: Controller, flexible: np.ndarray) -> None:
        """Reset ``controller`` and step it on every tick from now on.

        Parameters
        ----------
        controller
            A flexjoint controller (its own model).
        flexible
            Indices (n_f,) of the flexible joints (their ``joint_states`` effort is ``tau_s``).
        """
        self.controller, self.flexible = controller, np.asarray(flexible, dtype=int)
        controller.reset()
        self.rotor = bool(controller.uses_rotor_angles)
        self._pub = self.create_publisher(Float64MultiArray, m.COMMANDS, m.TICK_QOS)
        self.create_subscription(m.JointState, m.JOINT_STATES, self._states, m.TICK_QOS)
        self.create_subscription(Float64MultiArray, m.A1_TOPIC, self._a1, m.TICK_QOS)
        if self.rotor:
            self.create_subscription(m.JointState, m.ROTOR_STATES, self._rotors, m.TICK_QOS)
        if self.report_every > 0:
            self.create_timer(self.report_every, self._report)
        self._last_tick = time.monotonic()

    def idle(self, timeout: float | None) -> bool:
        """True when no tick arrived for ``timeout`` [s] since the last one (or the start)."""
        return timeout is not None and time.monotonic() - self._last_tick > timeout

    def _states(self, msg: m.JointState) -> None:
        self._add(m.stamp_key(msg.header.stamp.sec, msg.header.stamp.nanosec), "states", msg)

    def _rotors(self, msg: m.JointState) -> None:
        self._add(m.stamp_key(msg.header.stamp.sec, msg.header.stamp.nanosec), "rotor", msg)

    def _a1(self, msg: Float64MultiArray) -> None:
        try:
            key = m.time_key(m.split_a1(msg)[0])
        except FlexJointError as exc:
            self.get_logger().error(f"ignored a {m.A1_TOPIC} message: {exc}")
            return
        self._add(key, "a1", msg)

    def _add(self, key: int, part: str, msg: Any) -> None:
        if key <= self._last or self.failed:
            return  # a tick stepped already (or an old one)
        parts = self._parts.setdefault(key, {})
        parts[part] = msg
        if "states" in parts and "a1" in parts and ("rotor" in parts or not self.rotor):
            for old in [k for k in self._parts if k <= key]:
                del self._parts[old]
            self._last, self._last_tick = key, time.monotonic()
            self._step(parts)

    def _step(self, parts: dict[str, Any]) -> None:
        try:
            meas = m.measurement(parts["states"], parts["a1"], self.flexible, parts.get("rotor"))
            start = time.perf_counter()
            out = self.controller.step(meas)
            self.steps.append(time.perf_counter() - start)
            u = np.asarray(out.u, dtype=float)
        except (FlexJointError, ValueError, IndexError) as exc:
            self.failed = True  # a controller that cannot step sends nothing more
            self.get_logger().error(f"the controller stopped: {exc}")
            return
        self._pub.publish(m.command(u))

    def step_times(self) -> dict[str, Any]:
        """The controller steps' count, median and p99 [s] so far."""
        s = np.array(self.steps)
        if not s.size:
            return {"count": 0, "median": None, "p99": None}
        return {
            "count": int(s.size),
            "median": float(np.median(s)),
            "p99": float(np.percentile(s, 99)),
        }

    def _report(self) -> None:
        st = self.step_times()
        if st["count"]:
            self.get_logger().info(
                f"step time: median {1e6 * st['median']:.1f} us, p99 {1e6 * st['p99']:.1f} us "
                f"over {st['count']} steps"
            )


__all__ = ["ControlNode"]
