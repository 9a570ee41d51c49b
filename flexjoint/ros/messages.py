"""The topics, their QoS and the messages between ``ros-sim`` and ``ros-control`` (docs/ros.md).

One tick of the simulator is published as

* ``joint_states`` (``sensor_msgs/JointState``): every joint's link position
  ``q`` [rad or m] and velocity ``q'``; effort = the spring torque ``tau_s``
  [N m] (a rigid joint, which has no spring: the joint torque it was given);
* ``rotor_states`` (``sensor_msgs/JointState``): the flexible joints' link-side
  rotor angles ``q_m``, rates ``q_m'`` and the motor torque applied (effort);
* ``flexjoint/a1`` (``std_msgs/Float64MultiArray``): the A1 signals that no
  standard message carries, ``[t, tau_s', lambda, lambda']`` (labelled
  dimensions), with ``t`` [s] the tick's simulated time as float64;
* ``contact_wrench`` (``geometry_msgs/WrenchStamped``): the force of the
  surface on the tool, ``sum_i (dPhi_i/dX)^T lambda_i`` [N] in world axes;
* ``/clock`` (``rosgraph_msgs/Clock``): the simulated time.

The URDF is latched on ``robot_description`` (``std_msgs/String``, transient
local). Commands arrive on ``effort_controller/commands``
(``std_msgs/Float64MultiArray``, one motor torque [N m] per joint in the order
of ``joint_states``), the topic of ros2_control's forward-command controller
named ``effort_controller``.
"""

from __future__ import annotations

import array
import math
from collections.abc import Sequence

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from flexjoint.plant.measurement import Measurement, RotorMeasurement
from flexjoint.ros.errors import RosError

JOINT_STATES = "joint_states"
ROTOR_STATES = "rotor_states"
A1_TOPIC = "flexjoint/a1"
WRENCH = "contact_wrench"
CLOCK = "/clock"
ROBOT_DESCRIPTION = "robot_description"
COMMANDS = "effort_controller/commands"
#: The labels of ``flexjoint/a1``'s dimensions, in order.
A1_LABELS: tuple[str, ...] = ("t", "dtau_s", "lambda", "dlambda")

#: Every tick's topics and the commands: reliable (lockstep loses no tick), the last 10 kept.
TICK_QOS = QoSProfile(
    depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST
)
#: ``robot_description``: one message kept for late subscribers (transient local).
LATCHED_QOS = QoSProfile(
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)


def stamp_key(sec: int, nanosec: int) -> int:
    """A stamp as integer nanoseconds (the key that pairs a tick's messages)."""
    return int(sec) * 1_000_000_000 + int(nanosec)


def time_key(t: float) -> int:
    """Simulated time ``t`` [s] as integer nanoseconds (what the stamps carry)."""
    return round(t * 1e9)


def doubles(values: object) -> array.array:
    """``values`` as the ``array.array('d')`` that a float64[] message field keeps."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(values, dtype=float).ravel().tobytes())
    return out


def _stamp(msg_header: object, t: float) -> None:
    key = time_key(t)
    stamp = msg_header.stamp  # type: ignore[attr-defined]
    stamp.sec, stamp.nanosec = divmod(key, 1_000_000_000)


def joint_state(
    t: float, names: Sequence[str], q: np.ndarray, dq: np.ndarray, effort: np.ndarray
) -> JointState:
    """A ``JointState`` stamped ``t`` [s]: positions, velocities, efforts (n,) each."""
    msg = JointState()
    _stamp(msg.header, t)
    msg.name = list(names)
    msg.position, msg.velocity, msg.effort = (doubles(a) for a in (q, dq, effort))
    return msg


def a1_array(t: float, dtau_s: np.ndarray, lam: np.ndarray, dlam: np.ndarray) -> Float64MultiArray:
    """``flexjoint/a1``: ``[t, tau_s' (n_f,), lambda (kappa,), lambda' (kappa,)]``, labelled."""
    parts = (np.array([t]), dtau_s, lam, dlam)
    msg = Float64MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label=label, size=int(np.size(p)), stride=int(np.size(p)))
        for label, p in zip(A1_LABELS, parts, strict=True)
    ]
    msg.data = doubles(np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts]))
    return msg


def split_a1(msg: Float64MultiArray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """``(t, tau_s', lambda, lambda')`` of a ``flexjoint/a1`` message.

    Raises
    ------
    RosError
        The labels or sizes are not those of :func:`a1_array`.
    """
    labels = tuple(d.label for d in msg.layout.dim)
    sizes = [int(d.size) for d in msg.layout.dim]
    data = np.asarray(msg.data, dtype=float)
    if labels != A1_LABELS or sizes[0] != 1 or sum(sizes) != data.size:
        raise RosError(
            f"a {A1_TOPIC} message must have dimensions {A1_LABELS} (t of size 1) covering its "
            f"data; got {labels} of sizes {sizes} for {data.size} numbers"
        )
    a, b, c = 1, 1 + sizes[1], 1 + sizes[1] + sizes[2]
    return float(data[0]), data[a:b].copy(), data[b:c].copy(), data[c:].copy()


def measurement(
    states: JointState,
    a1: Float64MultiArray,
    flexible: np.ndarray,
    rotor: JointState | None = None,
) -> Measurement:
    """The controller's :class:`Measurement` from one tick's messages.

    Parameters
    ----------
    states, a1
        That tick's ``joint_states`` and ``flexjoint/a1``.
    flexible
        Indices (n_f,) of the flexible joints in ``joint_states``' order (their
        effort is ``tau_s``).
    rotor
        That tick's ``rotor_states`` for a controller fed rotor angles (a
        :class:`RotorMeasurement` then), else None.
    """
    t, dtau_s, lam, dlam = split_a1(a1)
    q = np.array(states.position, dtype=float)
    dq = np.array(states.velocity, dtype=float)
    tau_s = np.array(states.effort, dtype=float)[flexible]
    if rotor is None:
        return Measurement(t, q, dq, tau_s, dtau_s, lam, dlam)
    qm, dqm = np.array(rotor.position, dtype=float), np.array(rotor.velocity, dtype=float)
    return RotorMeasurement(t, q, dq, tau_s, dtau_s, lam, dlam, qm, dqm)


def wrench(t: float, frame: str, force: np.ndarray) -> WrenchStamped:
    """The contact force (3,) [N] as a ``WrenchStamped`` in ``frame``, zero torque."""
    msg = WrenchStamped()
    _stamp(msg.header, t)
    msg.header.frame_id = frame
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(v) for v in force)
    return msg


def clock(t: float) -> Clock:
    """``/clock`` at simulated time ``t`` [s]."""
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(time_key(t), 1_000_000_000)
    return msg


def command(u: np.ndarray) -> Float64MultiArray:
    """An effort command: one motor torque (n,) [N m] per joint (no layout, as ros2_control's)."""
    msg = Float64MultiArray()
    msg.data = doubles(u)
    return msg


def check_command(data: Sequence[float], n: int) -> np.ndarray:
    """The command's torques (n,) [N m], or a :class:`RosError` saying what is wrong.

    Refused: a length other than ``n`` and any value that is not finite.
    """
    u = np.asarray(data, dtype=float).ravel()
    if u.size != n:
        raise RosError(
            f"refused a command of {u.size} values on {COMMANDS}: the arm has {n} joints; send "
            f"one torque [N m] per joint in the order of {JOINT_STATES}"
        )
    bad = [i for i, v in enumerate(u) if not math.isfinite(v)]
    if bad:
        raise RosError(
            f"refused a command with non-finite values at positions {bad} on {COMMANDS}: "
            f"{u.tolist()}; send finite torques [N m]"
        )
    return u


__all__ = [
    "A1_LABELS",
    "A1_TOPIC",
    "CLOCK",
    "COMMANDS",
    "JOINT_STATES",
    "LATCHED_QOS",
    "ROBOT_DESCRIPTION",
    "ROTOR_STATES",
    "TICK_QOS",
    "WRENCH",
    "a1_array",
    "check_command",
    "clock",
    "command",
    "doubles",
    "joint_state",
    "measurement",
    "split_a1",
    "stamp_key",
    "time_key",
    "wrench",
]
