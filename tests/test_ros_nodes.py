"""``flexjoint ros-sim`` and ``ros-control`` as real nodes in separate processes (docs/ros.md).

Each test has its own ROS domain on the loopback; every process is stopped in
the fixtures' teardown (tests/ros_nodes.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import require_native
from ros_nodes import ROOT, new_domain, nodes, peer, require_ros  # noqa: F401

import flexjoint as fj
from flexjoint.model.sources import urdf_text
from flexjoint.scenarios import build
from flexjoint.scenarios.any_arm import arm_scenario


@pytest.fixture(autouse=True)
def _ros() -> None:
    require_ros()


#: The slow tier (README, Tests): every test starts ROS 2 node processes.
pytestmark = pytest.mark.slow

IRIS_URDF = str(ROOT / "urdf" / "iris.urdf")
#: (run options, the controller's if other, the same run built here): a named scenario on
#: both backends, and any arm (IRIS from its URDF, a rigid elbow, its tool on a sphere)
#: through --robot, the controller's surface given as a ROS parameter.
CASES = {
    "iris-known-native": (
        ["--scenario", "iris-known", "--duration", "2", "--backend", "native"],
        None,
        lambda: build("iris-known", 2.0, backend="native"),
    ),
    "iris-known-python": (
        ["--scenario", "iris-known", "--duration", "0.1", "--backend", "python"],
        None,
        lambda: build("iris-known", 0.1, backend="python"),
    ),
    "iris-urdf-rigid-elbow-sphere": (
        ["--robot", IRIS_URDF, "--rigid", "joint2", "--surface", "sphere", "--duration", "0.2"],
        ["--robot", IRIS_URDF, "--rigid", "joint2", "--duration", "0.2"]
        + ["--ros-args", "-p", "surface:=sphere"],
        lambda: arm_scenario(IRIS_URDF, rigid="joint2", surface="sphere", duration=0.2),
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_lockstep_closed_loop_equals_the_one_process_run(nodes, tmp_path, case):  # noqa: F811
    options, control, reference = CASES[case]
    if "native" in options:
        require_native()
    domain = ["--domain-id", str(new_domain())]
    out = tmp_path / "sim.npz"
    sim = nodes("sim", "ros-sim", *options, *domain, "--out", str(out))
    ctl = nodes("ctl", "ros-control", *domain, "--report-every", "0", *(control or options))
    assert sim.wait(timeout=120) == 0, sim.stderr
    assert ctl.stop() == 130, ctl.stderr  # Ctrl-C: the node reports and stops
    assert "step time: median" in ctl.stdout
    ros = fj.RunLog.load(out)
    b = reference()
    one = fj.simulate(b.plant, b.controller, b.x0, b.duration, loop="python")
    assert len(ros) == len(one) == round(b.duration / 1e-3) + 1
    for name in ("q", "dq", "qm", "dqm", "u", "lam", "tau_s", "psi"):
        np.testing.assert_allclose(getattr(ros, name), getattr(one, name), rtol=1e-12, atol=1e-12)
    assert ros.metadata["status"] == "completed" and ros.metadata["commands_refused"] == 0
    assert "command round trip: median" in sim.stdout


def _iris_sim(nodes, domain: int, *options: str):  # noqa: F811
    """``ros-sim`` of iris-known in ``domain``."""
    return nodes("sim", "ros-sim", "--scenario", "iris-known", "--domain-id", str(domain), *options)


def test_a_late_subscriber_receives_the_urdf(nodes, peer):  # noqa: F811
    from std_msgs.msg import String

    from flexjoint.ros.messages import LATCHED_QOS, ROBOT_DESCRIPTION

    domain = new_domain()
    sim = _iris_sim(nodes, domain)
    sim.wait_for_text("waiting for subscribers", timeout=60)  # published before this line
    p = peer(domain)
    got: list[str] = []
    p.node.create_subscription(String, ROBOT_DESCRIPTION, lambda m: got.append(m.data), LATCHED_QOS)
    assert p.spin_until(lambda: got, timeout=20), sim.stderr
    assert got[0] == urdf_text(fj.load_iris().source)
    assert "<robot" in got[0]


class _Driver:
    """The test as the controller: reads rotor_states and /clock, publishes commands."""

    def __init__(self, p) -> None:
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray

        from flexjoint.ros import messages as m

        self.m, self.p = m, p
        self.rotor: list[np.ndarray] = []
        self.clock: list[float] = []
        p.node.create_subscription(
            JointState, m.ROTOR_STATES, lambda s: self.rotor.append(np.array(s.effort)), m.TICK_QOS
        )
        p.node.create_subscription(
            JointState, m.JOINT_STATES, lambda s: None, m.TICK_QOS
        )  # the simulator waits for subscribers of its ticks
        p.node.create_subscription(Float64MultiArray, m.A1_TOPIC, lambda s: None, m.TICK_QOS)
        p.node.create_subscription(
            Clock, m.CLOCK, lambda c: self.clock.append(c.clock.sec + 1e-9 * c.clock.nanosec), 10
        )
        self.pub = p.node.create_publisher(Float64MultiArray, m.COMMANDS, m.TICK_QOS)

    def send(self, values) -> None:
        msg = self.m.command(np.zeros(0))
        msg.data = [float(v) for v in values]
        self.pub.publish(msg)

    def next_tick(self, count: int, timeout: float = 20.0) -> np.ndarray:
        assert self.p.spin_until(lambda: len(self.rotor) >= count, timeout), "no tick"
        return self.rotor[count - 1]


def test_a_bad_command_is_refused_and_the_arm_held(nodes, peer, tmp_path):  # noqa: F811
    domain = new_domain()
    out = tmp_path / "sim.npz"
    sim = _iris_sim(nodes, domain, "--out", str(out))
    d = _Driver(peer(domain))
    assert np.allclose(d.next_tick(1, timeout=60), 0.0)  # tick 0: nothing commanded yet
    c1, c2 = np.array([0.5, -0.3]), np.array([-0.2, 0.1])
    d.send(c1)
    np.testing.assert_array_equal(d.next_tick(2), c1)
    d.send([1.0, 2.0, 3.0])  # wrong length
    np.testing.assert_array_equal(d.next_tick(3), c1)
    d.send([float("nan"), 0.0])
    np.testing.assert_array_equal(d.next_tick(4), c1)
    d.send(c2)
    np.testing.assert_array_equal(d.next_tick(5), c2)
    assert sim.proc.poll() is None  # nothing crashed
    assert sim.stop() == 130
    err = sim.stderr
    assert "refused a command of 3 values" in err and "the arm has 2 joints" in err
    assert "refused a command with non-finite values at positions [0]" in err
    assert "Traceback" not in err
    log = fj.RunLog.load(out)
    assert log.metadata["commands_refused"] == 2 and log.status == "interrupted"
    np.testing.assert_array_equal(log.u[:4], [c1, c1, c1, c2])


def test_lockstep_holds_when_the_controller_stops(nodes, peer):  # noqa: F811
    domain = new_domain()
    sim = _iris_sim(nodes, domain, "--hold-timeout", "0.5")
    d = _Driver(peer(domain))
    for tick in range(1, 21):  # a controller that answers 20 ticks, then stops publishing
        d.next_tick(tick, timeout=60)
        d.send([0.1, 0.0])
    d.next_tick(21)
    sim.wait_for_text("the simulation holds until a command arrives (lockstep)", timeout=10)
    d.p.spin_until(lambda: False, timeout=1.0)
    assert len(d.clock) == 21 and d.clock[-1] == pytest.approx(0.020)  # no tick without one
    assert sim.proc.poll() is None
    d.send([0.1, 0.0])  # a command again: the next tick
    d.next_tick(22)


def test_realtime_warns_and_holds_the_last_command(nodes, peer, tmp_path):  # noqa: F811
    domain = new_domain()
    out = tmp_path / "sim.npz"
    sim = _iris_sim(nodes, domain, "--mode", "realtime", "--hold-timeout", "0.5", "--out", str(out))
    d = _Driver(peer(domain))
    d.next_tick(1, timeout=60)
    c1 = np.array([0.3, 0.2])
    d.send(c1)
    sim.wait_for_text("holding the last command [0.3, 0.2] (real time)", timeout=10)
    before = len(d.clock)
    d.p.spin_until(lambda: False, timeout=1.0)
    assert len(d.clock) > before  # real time goes on
    assert sim.stop() == 130
    log = fj.RunLog.load(out)
    assert log.metadata["ros_mode"] == "realtime" and np.any(log.u != 0)
    first = int(np.argmax(np.any(log.u != 0, axis=1)))  # the tick the command arrived in
    np.testing.assert_array_equal(log.u[:first], 0.0)
    np.testing.assert_array_equal(log.u[first:], np.tile(c1, (len(log) - first, 1)))
