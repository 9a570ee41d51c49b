"""flexjoint.ros.messages: one tick's messages carry the A1 signals exactly (float64)."""

from __future__ import annotations

import numpy as np
import pytest
from ros_nodes import require_ros

from flexjoint.plant.measurement import Measurement, RotorMeasurement
from flexjoint.ros.errors import RosError

require_ros()
from flexjoint.ros import messages as m  # noqa: E402


def test_a_tick_round_trips_to_the_same_measurement():
    rng = np.random.default_rng(1)
    t = 0.123  # not a whole number of nanoseconds in binary: the float rides in flexjoint/a1
    q, dq, tau_s, dtau_s = rng.normal(size=3), rng.normal(size=3), *rng.normal(size=(2, 2))
    lam, dlam = rng.normal(size=1), rng.normal(size=1)
    effort = np.array([tau_s[0], 9.0, tau_s[1]])  # joint 1 is rigid: its effort is not tau_s
    states = m.joint_state(t, ["a", "b", "c"], q, dq, effort)
    a1 = m.a1_array(t, dtau_s, lam, dlam)
    assert m.stamp_key(states.header.stamp.sec, states.header.stamp.nanosec) == m.time_key(t)
    meas = m.measurement(states, a1, np.array([0, 2]))
    assert type(meas) is Measurement and meas.t == t
    got = (meas.q, meas.dq, meas.tau_s, meas.dtau_s, meas.lam, meas.dlam)
    for g, want in zip(got, (q, dq, tau_s, dtau_s, lam, dlam), strict=True):
        np.testing.assert_array_equal(g, want)  # float64 all the way: exact


def test_rotor_states_make_a_rotor_measurement():
    rng = np.random.default_rng(2)
    q, qm = rng.normal(size=2), rng.normal(size=2)
    states = m.joint_state(0.0, ["a", "b"], q, q, q)
    rotor = m.joint_state(0.0, ["a", "b"], qm, 2 * qm, np.zeros(2))
    meas = m.measurement(states, m.a1_array(0.0, q, np.zeros(0), np.zeros(0)), np.arange(2), rotor)
    assert isinstance(meas, RotorMeasurement)
    np.testing.assert_array_equal(meas.qm, qm)
    np.testing.assert_array_equal(meas.dqm, 2 * qm)
    assert meas.lam.shape == (0,)


def test_an_a1_message_of_another_layout_is_refused():
    msg = m.a1_array(0.0, np.zeros(2), np.zeros(1), np.zeros(1))
    msg.layout.dim[1].label = "something"
    with pytest.raises(RosError, match="must have dimensions"):
        m.split_a1(msg)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ([1.0], "refused a command of 1 values"),
        ([1.0, 2.0, 3.0], "the arm has 2 joints"),
        ([1.0, float("nan")], r"non-finite values at positions \[1\]"),
        ([float("inf"), 0.0], r"non-finite values at positions \[0\]"),
    ],
)
def test_bad_commands_are_refused(data, match):
    with pytest.raises(RosError, match=match):
        m.check_command(data, 2)


def test_commands_clock_and_wrench_carry_their_values():
    u = np.array([0.1, -2.5])
    np.testing.assert_array_equal(m.check_command(m.command(u).data, 2), u)
    c = m.clock(1.5)
    assert (c.clock.sec, c.clock.nanosec) == (1, 500_000_000)
    w = m.wrench(0.25, "tool", np.array([1.0, 2.0, -3.0]))
    assert w.header.frame_id == "tool" and w.header.stamp.nanosec == 250_000_000
    f = w.wrench.force
    assert (f.x, f.y, f.z) == (1.0, 2.0, -3.0) and w.wrench.torque.z == 0.0
