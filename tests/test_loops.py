"""Each joint's sampled loop with its link friction (flexjoint.controllers.tuning.loops).

The reference for :func:`joint_loop_matrix` is the real closed loop: a carriage on a
prismatic joint held by a wall carries a disc spinning about the carriage's axis,
with its centre of mass on that axis. Its inertia matrix is diagonal and gravity does
no work, so the spin joint's loop decouples exactly, and the tick-map Jacobian of the
real plant and controller (:func:`~flexjoint.controllers.tuning.sampled.tick_jacobian`,
central differences) restricted to the spin joint's six states must equal the 6 x 6
matrix, with the link damping ``d + f_c / w_l`` of the URDF (the slope of
``tau_fl`` at rest) in the plant and in the controller's compensation.
"""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.controllers.gains import Gains
from flexjoint.controllers.recipe import two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.controllers.tuning.loops import (
    LoopJoint,
    joint_loop_matrix,
    joint_loops,
    link_friction_slopes,
    loop_joints,
    radius,
)
from flexjoint.controllers.tuning.sampled import tick_jacobian
from flexjoint.plant.plant import Plant

#: The disc: inertia about its axis [kg m^2] (xarm7's link 7 along the constraint: 1.37e-4),
#: URDF damping [N m s/rad] and friction [N m] (xarm7's joint 7).
DISC_INERTIA, DAMPING, COULOMB = 1.4e-4, 2.0, 1.0
DRIVE = {
    "inertia": 0.05,
    "damping": 0.5,
    "stiffness": 5000.0,
}  # flexjoint.model.robot.default_drive
T = 1e-3
SPIN_GAINS = (0.35, 200.0, 8e-4, 85.0)  # K_lD, Lambda_l, K_tD, Lambda_t of the spin joint

URDF = f"""<robot name="spinner">
<link name="base"/>
<link name="carriage"><inertial><origin xyz="0 0 0"/><mass value="1"/>
<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
<link name="disc"><inertial><origin xyz="0 0 0"/><mass value="0.1"/>
<inertia ixx="{DISC_INERTIA}" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/>
<axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="1"/>
<dynamics damping="{DAMPING}" friction="{COULOMB}"/></joint>
<joint name="spin" type="revolute"><parent link="carriage"/><child link="disc"/>
<axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="100" velocity="10"/>
<dynamics damping="{DAMPING}" friction="{COULOMB}"/></joint>
</robot>"""


def spinner(friction: bool) -> tuple[fj.ConstrainedRobot, ConstrainedReference]:
    """The carriage against a wall x = 0, the disc turning 0.1 rad in 2 s."""
    drive = fj.JointDrive(**DRIVE)
    robot = fj.load_urdf(URDF, fj.Drives.uniform(["slide", "spin"], drive))
    robot = robot.with_urdf_friction(friction)
    wall = fj.Plane("carriage", point=(0.0, 0.0, 0.0), normal=(1.0, 0.0, 0.0))
    system = fj.ConstrainedRobot(robot, wall, independent=["spin"], q_ref=np.zeros(2))
    motion = Polynomial([0.0], [0.1], 2.0, order=9)
    return system, ConstrainedReference(system, motion, 1.0, q_guess=np.zeros(2))


def compare_with_the_real_loop(
    friction: bool, derivatives: str, backend: str, step: float = 1e-6
) -> None:
    system, ref = spinner(friction)
    gains = Gains.make(
        2, 1, K_lD=[1.0, SPIN_GAINS[0]], Lambda_l=SPIN_GAINS[1], k_I=50.0,
        K_tD=[1e-3, SPIN_GAINS[2]], Lambda_t=[100.0, SPIN_GAINS[3]],
    )  # fmt: skip
    ctrl = two_stage(
        system, ref, gains, derivatives=derivatives, period=T, backend=backend, jet_step=2e-5,
        allow_unstable_gains=True,
    )  # fmt: skip
    J = tick_jacobian(ctrl, Plant(system, backend=backend), 0.0, step)  # at rest: q_d' = 0
    # xi = (q1, q1', q_m (2), q_m' (2), z, tau_prev (2), tau'_prev (2), u_prev (2)): the spin
    # joint's p, p', q_m, q_m', tau_sd_prev, tau_sd'_prev
    spin = [0, 1, 3, 5, 8, 10]
    assert np.max(np.abs(J[np.ix_(spin, [2, 4, 6, 7, 9, 11])])) < 1e-6 * np.max(np.abs(J))
    c = DAMPING + COULOMB / system.robot.link_friction_width if friction else 0.0
    M = joint_loop_matrix(LoopJoint(DISC_INERTIA, *DRIVE.values(), c), SPIN_GAINS, T, derivatives)
    # the plant's RK4 steps of 1e-4 s resolve the damped link's fast pole (-2.0e4 1/s) to 3e-5
    np.testing.assert_allclose(J[np.ix_(spin, spin)], M, rtol=1e-4, atol=1e-6 * np.abs(M).max())


@pytest.mark.parametrize("friction", [False, True])
def test_the_joint_loop_is_the_real_loops_tick_map(friction: bool, backend: str) -> None:
    compare_with_the_real_loop(friction, "difference", backend)


@pytest.mark.parametrize("friction", [False, True])
def test_the_joint_loop_with_model_derivatives_is_the_real_loops_tick_map(friction: bool) -> None:
    # derivatives="model" runs in Python only. Its loop here has u / p = 1.8e7 N m/rad: the
    # tick Jacobian's default step (1e-6 rad) would push the link's speed to several w_l
    # within the tick, out of the tanh's linear range, so the step is 1e-8
    compare_with_the_real_loop(friction, "model", "python", step=1e-8)


def test_link_damping_changes_the_loop() -> None:
    # the light link of xarm7's joint 7: undamped, its spring mode sqrt(K_s / a) = 6.0e3 rad/s
    # lies beyond the Nyquist rate pi / T = 3.1e3 rad/s and these gains do not hold it; with
    # its URDF damping (c^2 > 4 a K_s: no spring mode left) they do
    undamped, damped = (LoopJoint(1.37e-4, *DRIVE.values(), c) for c in (0.0, 3.0))
    assert radius(joint_loop_matrix(undamped, SPIN_GAINS, T, "difference")) > 1.0
    assert radius(joint_loop_matrix(damped, SPIN_GAINS, T, "difference")) < 1.0
    for derivatives in ("difference", "model"):
        zero = LoopJoint(1.37e-4, *DRIVE.values())
        np.testing.assert_array_equal(
            joint_loop_matrix(zero, SPIN_GAINS, T, derivatives),
            joint_loop_matrix(LoopJoint(1.37e-4, *DRIVE.values(), 0.0), SPIN_GAINS, T, derivatives),
        )


def test_link_friction_slopes_span_the_tanh() -> None:
    xarm = fj.load_example_robot("xarm7")
    lo, hi = link_friction_slopes(xarm)
    np.testing.assert_array_equal(lo, [10, 10, 5, 5, 5, 2, 2])  # the URDF's damping
    np.testing.assert_allclose(hi, lo + 1.0 / xarm.link_friction_width)  # + f_c / w_l
    assert link_friction_slopes(xarm.with_urdf_friction(False)) == ()
    system, _ = spinner(True)
    joints = loop_joints(system.robot, np.array([np.inf, DISC_INERTIA]))
    w_l = system.robot.link_friction_width
    assert [d.c for d in joints[1]] == [DAMPING, DAMPING + COULOMB / w_l]
    assert loop_joints(spinner(False)[0].robot, np.ones(2))[1][0].c == 0.0


def test_joint_loops_take_the_worst_damping() -> None:
    drives = tuple(np.full(1, v) for v in DRIVE.values())
    gains = tuple(np.full(1, g) for g in SPIN_GAINS)
    a = np.array([1.37e-4])
    both = joint_loops(drives, a, gains, T, damping=(np.zeros(1), np.full(1, 3.0)))
    alone = [joint_loops(drives, a, gains, T, damping=(np.full(1, c),)).joint[0] for c in (0, 3)]
    assert both.joint[0] == max(alone) > 1.0
