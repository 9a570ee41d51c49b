"""Mixed rigid and flexible joints in the plant (docs/rigid_joints.md), on both backends.

The closed form of the 2-link IRIS arm (docs/iris.md, a1..a5 of the paper's Table 1) is
written out here, independent of Pinocchio: with joint 2 rigid its rotor inertia adds to
D_22 and its input acts on link 2 through ``u_2 - B_m,2 q_2'``.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import IRIS_RADIUS, Q2_STAR, zero_damping

import flexjoint as fj

A1, A2, A3, A4, A5 = 0.1499, 0.0311, 0.0235, 0.6762, 0.1288  # paper Table 1
G = 9.81


def closed_form_derivative(robot: fj.FlexibleJointRobot, x: np.ndarray, u: np.ndarray):
    """x' of IRIS with joint 1 flexible and joint 2 rigid, by hand (state (6,))."""
    q, v, qm1, vm1 = x[:2], x[2:4], x[4], x[5]
    I1, I2 = robot.rotor_inertia
    B1, B2 = robot.rotor_damping
    (K1,) = robot.stiffness
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    D = np.array([[A1 + 2 * A3 * c2, A2 + A3 * c2], [A2 + A3 * c2, A2 + I2]])
    h = A3 * s2
    Cv = np.array([-h * v[1] ** 2 - 2 * h * v[0] * v[1], h * v[0] ** 2])
    Gq = np.array(
        [A4 * G * np.cos(q[0]) + A5 * G * np.cos(q[0] + q[1]), A5 * G * np.cos(q[0] + q[1])]
    )
    tau_s1 = K1 * (qm1 - q[0])
    tau = np.array([tau_s1, u[1] - B2 * v[1]])
    a = np.linalg.solve(D, tau - Cv - Gq)
    am1 = (u[0] - B1 * vm1 - tau_s1) / I1
    return np.array([v[0], v[1], a[0], a[1], vm1, am1])


@pytest.fixture(scope="module")
def iris_elbow_rigid(iris: fj.FlexibleJointRobot) -> fj.FlexibleJointRobot:
    return iris.with_drives(iris.drives.with_rigid(["joint2"]))


def _free(robot: fj.FlexibleJointRobot) -> fj.ConstrainedRobot:
    return fj.ConstrainedRobot(robot, [])


def test_plant_derivative_matches_the_2_link_closed_form(iris_elbow_rigid, backend) -> None:
    plant = fj.Plant(_free(iris_elbow_rigid), backend=backend)
    assert plant.backend == backend and plant.size == 6
    rng = np.random.default_rng(7)
    for _ in range(10):
        x = np.concatenate([rng.uniform(-2, 2, 2), rng.normal(0, 1, 2), rng.normal(0, 1, 2)])
        u = rng.normal(0, 2, 2)
        np.testing.assert_allclose(
            plant.derivative(x, u), closed_form_derivative(iris_elbow_rigid, x, u),
            rtol=1e-10, atol=1e-10,
        )  # fmt: skip


def test_measurement_shapes_and_state(iris_elbow_rigid, backend) -> None:
    system = fj.ConstrainedRobot(
        iris_elbow_rigid, fj.Sphere("tool", center=(0, 0, 0), radius=IRIS_RADIUS),
        independent=["joint1"],
    )  # fmt: skip
    plant = fj.Plant(system, backend=backend)
    x = plant.state(np.array([0.3, Q2_STAR]))
    assert x.shape == (6,)
    # springs at static equilibrium: q_m = q + G(q) / K on the flexible joint
    q = x[:2]
    assert x[4] == pytest.approx(q[0] + iris_elbow_rigid.gravity(q)[0] / plant.robot.stiffness[0])
    u = np.array([0.2, -0.1])
    m = plant.measure(0.0, x, u, rotor=True)
    assert m.tau_s.shape == (1,) and m.dtau_s.shape == (1,) and m.qm.shape == (1,)
    assert m.tau_s[0] == pytest.approx(plant.robot.stiffness[0] * (x[4] - x[0]))
    with pytest.raises(fj.SimulationError, match=r"\(6,\)"):
        plant.derivative(np.zeros(8), u)
    with pytest.raises(fj.SimulationError, match="rigid joints"):
        plant.constraint_force(x)
    np.testing.assert_allclose(plant.constraint_force(x, u), m.lam, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("constrained", [False, True])
def test_energy_is_conserved_without_damping_or_input(iris, backend, constrained) -> None:
    robot = zero_damping(iris)
    robot = robot.with_drives(robot.drives.with_rigid(["joint2"]))
    if constrained:
        system = fj.ConstrainedRobot(
            robot, fj.Sphere("tool", center=(0, 0, 0), radius=IRIS_RADIUS),
            independent=["joint1"],
        )  # fmt: skip
        q0, v0 = np.array([0.3, Q2_STAR]), np.array([1.5, 0.0])
    else:
        system = _free(robot)
        q0, v0 = np.array([0.3, 0.8]), np.array([1.5, -2.0])
    plant = fj.Plant(system, backend=backend)
    x = plant.state(q0, v0, qm=q0[:1] + 0.01)
    u = np.zeros(2)
    E0 = plant.energy(x)
    energies = []
    for _ in range(100):
        x = plant.advance(x, u, 2e-3, max_step=1e-4)
        energies.append(plant.energy(x))
    drift = float(np.max(np.abs(np.array(energies) - E0)))
    assert drift < 1e-6 * max(1.0, abs(E0)), (drift, E0)
    # the rigid rotor's kinetic energy is counted: it is not the links' alone
    s = plant.split(x)
    links = iris.kinetic_energy(s.q, s.v)
    assert robot.kinetic_energy(s.q, s.v) == pytest.approx(
        links + 0.5 * robot.rotor_inertia[1] * s.v[1] ** 2, rel=1e-12
    )


def test_ur5_rigid_wrist_energy(ur5, backend) -> None:
    wrist = ["wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    robot = zero_damping(ur5)
    robot = robot.with_drives(robot.drives.with_rigid(wrist))
    plane = fj.Plane("tool0", point=(0.0, 0.0, 0.3), normal=(0.0, 0.0, 1.0))
    system = fj.ConstrainedRobot(robot, plane)
    q0 = system.project(np.array([0.3, -1.2, 1.4, -1.6, -1.4, 0.4]))
    plant = fj.Plant(system, backend=backend)
    x = plant.state(q0)
    assert x.shape == (18,)
    E0 = plant.energy(x)
    for _ in range(50):
        x = plant.advance(x, np.zeros(6), 2e-3, max_step=1e-4)
    assert abs(plant.energy(x) - E0) < 1e-6 * max(1.0, abs(E0))


def test_all_rigid_plant(iris, backend) -> None:
    robot = iris.with_drives(iris.drives.with_rigid(iris.joint_names))
    plant = fj.Plant(_free(robot), backend=backend)
    x = np.array([0.3, 0.8, 0.5, -0.2])
    u = np.array([0.4, 0.1])
    xd = plant.derivative(x, u)
    D = robot.mass_matrix(x[:2])
    tau = u - robot.rotor_damping * x[2:]
    np.testing.assert_allclose(
        xd[2:], np.linalg.solve(D, tau - robot.nonlinear_effects(x[:2], x[2:])), rtol=1e-10
    )
    m = plant.measure(0.0, x, u)
    assert m.tau_s.shape == (0,)


def test_bad_rotor_start_names_the_flexible_joints(iris_elbow_rigid) -> None:
    plant = fj.Plant(_free(iris_elbow_rigid), backend="python")
    with pytest.raises(fj.RobotModelError, match=r"1 finite numbers.*\['joint1'\]"):
        plant.state(np.array([0.3, 0.8]), qm=np.array([0.3, 0.8]))
    with pytest.raises(fj.SimulationError, match=r"shape \(6,\).*flexible"):
        plant.check_state(np.zeros(8))


def test_run_log_of_a_mixed_arm_keeps_n_columns(iris_elbow_rigid, tmp_path) -> None:
    from flexjoint.controllers.base import ConstantTorque

    plant = fj.Plant(_free(iris_elbow_rigid), backend="python")
    x0 = plant.state(np.array([0.3, 0.8]))
    u = np.array([0.5, 0.2])
    log = fj.simulate(plant, ConstantTorque(u, kappa=0), x0, 0.05)
    assert log.qm.shape == log.q.shape == (len(log), 2)
    np.testing.assert_array_equal(log.qm[:, 1], log.q[:, 1])  # the rigid rotor is its link
    np.testing.assert_array_equal(log.dqm[:, 1], log.dq[:, 1])
    K = iris_elbow_rigid.stiffness[0]
    np.testing.assert_allclose(log.tau_s[:, 0], K * (log.qm[:, 0] - log.q[:, 0]), rtol=1e-12)
    # the rigid joint's column: the torque its drive passes to the link, u - B_m q'
    B = iris_elbow_rigid.rotor_damping[1]
    np.testing.assert_allclose(log.tau_s[1:, 1], u[1] - B * log.dq[1:, 1], rtol=1e-12)
    loaded = fj.RunLog.load(log.save(tmp_path / "mixed.npz"))
    np.testing.assert_array_equal(loaded.qm, log.qm)
