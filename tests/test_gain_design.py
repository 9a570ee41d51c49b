"""Gains designed for the arm and the period (controllers.tuning.design, docs/gain_design.md).

The arm of issue 10: UR10 with notebook 02's drives, tool0 on a plane at 10 N.
The expected values are independent of the code: the sampled stability limits
``K T / inertia = 2`` of a double integrator under a zero-order hold (docs/gain_design.md),
and what a simulation of the true plant does.
"""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.analysis.metrics import run_metrics
from flexjoint.controllers.errors import GainError
from flexjoint.controllers.gains import Gains
from flexjoint.controllers.recipe import own_model, two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.controllers.tuning.loops import LoopJoint, motion_loop_radius, torque_loop_radius
from flexjoint.controllers.tuning.sampled import sampled_margin
from flexjoint.exceptions import DivergenceError
from flexjoint.scenarios.table import table_under

UR_Q0 = np.array([0.3, -1.2, 1.4, -1.6, -1.4, 0.4])
#: Notebook 02's gains before issue 10 (the ones that diverge on UR10).
NOTEBOOK_GAINS = {"K_lD": 5.0, "Lambda_l": 10.0, "k_I": 5.0, "K_tD": 0.01, "Lambda_t": 30.0}


Case = tuple[fj.ConstrainedRobot, fj.ConstrainedRobot, np.ndarray, ConstrainedReference]


def ur10_case() -> Case:
    """UR10 (notebook 02's drives), tool0 on a plane, q^1 moving 0.1 rad in 2 s."""
    drive = fj.JointDrive.from_motor(
        motor_inertia=2e-5, gear_ratio=100, stiffness=4000.0, motor_damping=2e-4
    )
    names = fj.load_example_robot("ur10").joint_names
    robot = fj.load_example_robot("ur10", fj.Drives.uniform(names, drive))
    plane, _ = table_under(robot, "tool0", UR_Q0)
    system = fj.ConstrainedRobot(robot, plane, q_ref=UR_Q0)
    q0 = system.project(UR_Q0)
    model = own_model(system)
    q1 = q0[model.independent]
    ref = ConstrainedReference(model, Polynomial(q1, q1 + 0.1, 2.0, order=9), 10.0, q_guess=q0)
    return system, model, q0, ref


@pytest.fixture(scope="module")
def ur10() -> Case:
    return ur10_case()


def test_notebook_gains_on_ur10_predicted_unstable_and_diverge(ur10) -> None:
    system, model, q0, ref = ur10
    with pytest.raises(GainError, match=r"wrist_3_joint.*K_lD"):
        two_stage(model, ref, NOTEBOOK_GAINS)  # refused: the joint and the gain named
    c = two_stage(model, ref, NOTEBOOK_GAINS, allow_unstable_gains=True)
    check = c.gain_check
    assert check.lemma_ok and not check.sampled_ok  # Lemma 1 accepts them, the sampled check not
    assert check.sampled is not None and int(np.argmax(check.sampled)) == 5
    ((joint, gain, value, bound),) = check.limits
    assert (joint, gain, value) == ("wrist_3_joint", "K_lD", 5.0)
    assert 0.5 < bound < 5.0  # of the order of 2 D / T = 1.05 N m s/rad (D = 5.3e-4 kg m^2)
    margin = sampled_margin(c, times=[0.0, 1.0])
    assert margin.radius > 1.2  # ... the sampled loop does not
    assert set(margin.joints.tolist()) == {5}  # wrist_3, D = 5.3e-4 kg m^2
    plant = fj.Plant(system)
    with pytest.raises(DivergenceError):
        fj.simulate(plant, c, plant.state(q0), 0.5)


def test_designed_gains_on_ur10_predicted_stable_and_track(ur10) -> None:
    system, model, q0, ref = ur10
    gains = design_gains(model, 1e-3, reference=ref)
    assert isinstance(gains, Gains) and gains.check().ok
    c = two_stage(model, ref, gains)
    margin = sampled_margin(c, times=[0.0, 1.0, 2.0])
    assert margin.stable and margin.radius < 0.995
    plant = fj.Plant(system)
    log = fj.simulate(plant, c, plant.state(q0), 3.0)
    metrics = run_metrics(log, settle=2.5)
    assert metrics.max_tracking_error < 1e-6  # [rad] after the move
    assert metrics.max_force_error < 1e-3 * 10.0  # [N/m] well below 1 % of lam_d
    assert metrics.max_input < 1e3  # [N m]: bounded


def test_designed_gains_keep_their_margin(ur10) -> None:
    """Twice the designed gains (the stated margin 2) still give a stable sampled loop."""
    _, model, _, ref = ur10
    g = design_gains(model, 1e-3, reference=ref, margin=2.0)
    twice = Gains.make(
        g.n,
        g.kappa,
        K_lD=2 * g.motion.K_lD,
        Lambda_l=2 * g.motion.Lambda_l,
        k_I=2 * g.motion.k_I,
        K_tD=2 * g.torque.K_tD,
        Lambda_t=2 * g.torque.Lambda_t,
    )
    c = two_stage(model, ref, twice, allow_unstable_gains=True)
    assert sampled_margin(c, times=[0.0, 1.0]).stable


def test_a_shorter_period_allows_faster_gains(ur10) -> None:
    _, model, q0, _ = ur10
    slow = design_gains(model, 2e-3, q=q0, verify=False)
    fast = design_gains(model, 5e-4, q=q0, verify=False)
    assert np.all(fast.torque.Lambda_t > slow.torque.Lambda_t)
    assert np.all(fast.motion.Lambda_l > slow.motion.Lambda_l)


def xarm7_on_a_table(friction: bool) -> tuple[fj.ConstrainedRobot, np.ndarray]:
    """xarm7 (URDF damping 2-10 N m s/rad, friction 1 N m), link_eef on a table.

    On the generic drive of docs/gain_design.md on every joint (I_m 0.05 kg m^2, B_m 0.5
    N m s/rad, K_s 5000 N m/rad), not the one scaled to the arm that loading now gives.
    """
    names = fj.load_example_robot("xarm7").joint_names
    drives = fj.Drives.uniform(names, fj.JointDrive(0.05, 0.5, 5000.0))
    robot = fj.load_example_robot("xarm7", drives).with_urdf_friction(friction)
    q0 = np.array([0.0, 0.0, 0.0, 0.22, 0.0, 0.0, 0.0])  # neutral, clipped into the limits
    plane, _ = table_under(robot, "link_eef", q0)
    system = fj.ConstrainedRobot(robot, plane, q_ref=q0)
    return system, system.project(q0)


def test_the_design_sees_the_link_damping_of_a_light_link() -> None:
    # joint7's link along the constraint: a = 1.4e-4 kg m^2 on K_s = 5000 N m/rad. Undamped its
    # spring mode sqrt(K_s / a) = 6.0e3 rad/s lies beyond the Nyquist rate pi / T = 3.1e3 rad/s
    # and the design finds only a slow loop (2.4 1/s); with its URDF damping 2 N m s/rad
    # (+ f_c / w_l = 1 at rest) the link is overdamped (c^2 > 4 a K_s) and the loop fast
    rates = {}
    for friction in (False, True):
        system, q0 = xarm7_on_a_table(friction)
        g = design_gains(system, 1e-3, q=q0, verify=False)
        rates[friction] = float(np.min(g.motion.Lambda_l))
    assert rates[False] < 5.0 and rates[True] > 100.0


def test_torque_loop_limit_is_K_tD_T_over_I_ts_2() -> None:
    """A slow spring (1/sqrt(I_ts) << 1/T), no damping, Lambda_t -> 0: the r_t loop of
    (21) sampled is ``r_{k+1} = (1 - K_tD T / I_ts) r_k``, on the unit circle at 2."""
    T, I_m, K_s = 1e-3, 1.0, 1.0  # I_ts = 1 s^2
    d = LoopJoint(np.inf, I_m, 0.0, K_s)
    assert torque_loop_radius(d, 1.9 * (I_m / K_s) / T, 1e-6, T) < 1.0
    assert torque_loop_radius(d, 2.1 * (I_m / K_s) / T, 1e-6, T) > 1.0


def test_motion_loop_limit_is_K_lD_T_over_D_2() -> None:
    """The r_l loop of (19) with an ideal torque, Lambda_l -> 0: pole ``1 - K_lD T / a``."""
    T, a = 1e-3, 5.3e-4
    assert motion_loop_radius(a, 1.9 * a / T, 1e-6, T) < 1.0
    assert motion_loop_radius(a, 2.1 * a / T, 1e-6, T) > 1.0
    assert motion_loop_radius(a, 5.0, 10.0, T) > 8.0  # issue 10: K_lD T / D ~ 9.4 on wrist_3


@pytest.mark.parametrize(
    ("options", "word"),
    [
        ({"period": 0.0}, "period"),
        ({"period": "fast"}, "period"),
        ({"margin": 0.5}, "margin"),
        ({"max_rate": -1.0}, "max_rate"),
        ({"derivatives": "exact"}, "derivatives"),
        ({"q": np.zeros(3)}, "q must be"),
        ({}, "reference="),
    ],
)
def test_bad_options_are_named(ur10, options, word) -> None:
    _, model, _, _ = ur10
    with pytest.raises(GainError, match=word):
        design_gains(model, **options)


def test_max_rate_caps_the_motion_loop(ur10) -> None:
    _, model, q0, _ = ur10
    g = design_gains(model, 1e-3, q=q0, max_rate=20.0, verify=False)
    assert np.all(g.motion.Lambda_l <= 20.0 + 1e-12) and np.all(g.motion.k_I <= 20.0 + 1e-12)
