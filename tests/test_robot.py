import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj


@pytest.fixture(params=["iris", "panda", "ur5"])
def robot(request):
    return request.getfixturevalue(request.param)


def random_state(robot, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-2.0, 2.0, robot.n), rng.normal(0.0, 1.5, robot.n)


def test_mass_matrix_symmetric_positive_definite(robot):
    for seed in range(5):
        q, _ = random_state(robot, seed)
        D = robot.mass_matrix(q)
        np.testing.assert_allclose(D, D.T, atol=1e-14)
        assert np.linalg.eigvalsh(D).min() > 0


def test_dynamics_terms_agree_with_rnea(robot):
    # D a + C v + G = rnea(q, v, a): three Pinocchio algorithms against a fourth
    data = robot.model.createData()
    rng = np.random.default_rng(7)
    for seed in range(5):
        q, v = random_state(robot, seed)
        a = rng.normal(size=robot.n)
        lhs = robot.mass_matrix(q) @ a + robot.coriolis_matrix(q, v) @ v + robot.gravity(q)
        rhs = pin.rnea(robot.model, data, q, v, a)
        np.testing.assert_allclose(lhs, rhs, atol=1e-10)
        np.testing.assert_allclose(
            robot.nonlinear_effects(q, v),
            robot.coriolis_matrix(q, v) @ v + robot.gravity(q),
            atol=1e-10,
        )


def test_d_dot_minus_2c_is_skew(robot):
    h = 1e-6
    for seed in range(5):
        q, v = random_state(robot, seed)
        Ddot = (robot.mass_matrix(q + h * v) - robot.mass_matrix(q - h * v)) / (2 * h)
        N = Ddot - 2 * robot.coriolis_matrix(q, v)
        scale = max(1.0, np.abs(Ddot).max())
        np.testing.assert_allclose(N + N.T, 0.0, atol=1e-7 * scale)


def test_energies(robot):
    q, v = random_state(robot, 3)
    assert robot.kinetic_energy(q, v) == pytest.approx(0.5 * v @ robot.mass_matrix(q) @ v)
    # gravity torque is the gradient of the potential energy
    h = 1e-6
    grad = [
        (robot.potential_energy(q + h * e) - robot.potential_energy(q - h * e)) / (2 * h)
        for e in np.eye(robot.n)
    ]
    np.testing.assert_allclose(grad, robot.gravity(q), atol=1e-6)


def test_drive_terms(iris):
    q, qm = np.array([0.1, 0.2]), np.array([0.3, -0.1])
    vm = np.array([1.0, 2.0])
    K, Im, Bm = np.array([10.0, 8.5]), np.array([0.0909, 0.0204]), np.array([5.454, 1.632])
    np.testing.assert_allclose(iris.spring_torque(q, qm), K * (qm - q))
    np.testing.assert_allclose(iris.torque_inertia, Im / K)
    np.testing.assert_allclose(iris.torque_damping, Bm / K)
    dq, ddq, tau = np.array([0.5, -0.5]), np.array([2.0, 1.0]), np.array([0.3, 0.4])
    np.testing.assert_allclose(iris.torque_bias(dq, ddq, tau), Im * ddq + Bm * dq + tau)
    expected = 0.5 * (Im * vm * vm).sum() + 0.5 * (K * (qm - q) ** 2).sum()
    assert iris.drive_energy(q, qm, vm) == pytest.approx(expected, rel=1e-14)


def test_unknown_frame_and_joint(iris):
    with pytest.raises(fj.model.UnknownNameError) as info:
        iris.frame_id("gripper")
    assert "'gripper'" in str(info.value) and "'tool'" in str(info.value)
    with pytest.raises(fj.model.UnknownNameError, match="joint 'elbow'.*\\['joint1', 'joint2'\\]"):
        iris.joint_index("elbow")
    assert iris.frame_id("tool") == iris.model.getFrameId("tool")
    assert iris.joint_index("joint2") == 1


def test_unknown_frame_in_a_constraint(iris):
    with pytest.raises(fj.model.UnknownNameError, match="frame 'gripper' does not exist"):
        fj.ConstrainedRobot(iris, fj.Plane("gripper"))


def test_check_q(iris):
    np.testing.assert_array_equal(iris.check_q([1, 2]), [1.0, 2.0])
    with pytest.raises(fj.RobotModelError, match="shape \\(2,\\), got \\(3,\\)"):
        iris.check_q(np.zeros(3))
    with pytest.raises(fj.RobotModelError, match="finite"):
        iris.check_q([np.nan, 0.0], "qm")


def test_inertial_parameters_round_trip(panda):
    P = panda.inertial_parameters()
    assert P.shape == (70,)
    same = panda.with_inertial_parameters(P)
    q, v = random_state(panda, 0)
    np.testing.assert_allclose(same.mass_matrix(q), panda.mass_matrix(q), atol=1e-12)
    with pytest.raises(fj.RobotModelError, match="\\(70,\\)"):
        panda.with_inertial_parameters(P[:10])


def test_scaled_copy_is_wrong_on_purpose(iris):
    wrong = iris.scaled([1.3, 0.7], inertia=1.3, damping=0.7, stiffness=1.3)
    P, Pw = iris.inertial_parameters(), wrong.inertial_parameters()
    np.testing.assert_allclose(Pw[:10], 1.3 * P[:10])
    np.testing.assert_allclose(Pw[10:], 0.7 * P[10:])
    np.testing.assert_allclose(wrong.rotor_inertia, 1.3 * iris.rotor_inertia)
    np.testing.assert_allclose(wrong.rotor_damping, 0.7 * iris.rotor_damping)
    np.testing.assert_allclose(wrong.stiffness, 1.3 * iris.stiffness)
    # the link model is linear in P: D scales per link
    q = np.array([0.4, 1.1])
    assert not np.allclose(wrong.mass_matrix(q), iris.mass_matrix(q))
    np.testing.assert_allclose(iris.mass_matrix(q), fj.load_iris().mass_matrix(q))  # untouched


def test_with_drives(iris):
    drives = fj.Drives.uniform(iris.joint_names, fj.JointDrive(1.0, 0.0, 2.0))
    other = iris.with_drives(drives)
    np.testing.assert_array_equal(other.rotor_damping, [0.0, 0.0])
    np.testing.assert_allclose(iris.rotor_damping, [5.454, 1.632], rtol=1e-12)
    with pytest.raises(fj.DriveError, match="\\['joint2'\\]"):
        iris.with_drives(fj.Drives.of({"joint1": fj.JointDrive(1.0, 0.0, 2.0)}))


def test_model_is_copied(iris):
    robot = fj.FlexibleJointRobot(iris.model, iris.drives)
    robot.model.inertias[1] = pin.Inertia.Zero()
    assert iris.model.inertias[1].mass > 0


def test_repr_and_neutral(ur5):
    assert "n=6" in repr(ur5)
    np.testing.assert_array_equal(ur5.neutral(), np.zeros(6))
