"""The IRIS arm against the closed form of docs/iris.md (with H11 = a1 + 2 a3 cos q2)."""

import numpy as np
import pinocchio as pin
import pytest
from conftest import IRIS_RADIUS, L1, L2, Q2_STAR, point

import flexjoint as fj

A1, A2, A3, A4, A5 = 0.1499, 0.0311, 0.0235, 0.6762, 0.1288  # paper Table 1
G = 9.81


def closed_form_D(q):
    c2 = np.cos(q[1])
    return np.array([[A1 + 2 * A3 * c2, A2 + A3 * c2], [A2 + A3 * c2, A2]])


def closed_form_dD_dq2(q):
    s2 = np.sin(q[1])
    return np.array([[-2 * A3 * s2, -A3 * s2], [-A3 * s2, 0.0]])


def closed_form_C(q, v):
    h = A3 * np.sin(q[1])
    return np.array([[-h * v[1], -h * (v[0] + v[1])], [h * v[0], 0.0]])


def christoffel_C(q, v):
    """C_ij = sum_k c_ijk v_k, c_ijk = (dD_ij/dq_k + dD_ik/dq_j - dD_jk/dq_i) / 2."""
    dD = [np.zeros((2, 2)), closed_form_dD_dq2(q)]  # D depends on q2 only
    C = np.zeros((2, 2))
    for i in range(2):
        for j in range(2):
            for k in range(2):
                C[i, j] += 0.5 * (dD[k][i, j] + dD[j][i, k] - dD[i][j, k]) * v[k]
    return C


def closed_form_G(q):
    return np.array(
        [A4 * G * np.cos(q[0]) + A5 * G * np.cos(q[0] + q[1]), A5 * G * np.cos(q[0] + q[1])]
    )


@pytest.fixture(scope="module")
def states():
    rng = np.random.default_rng(1234)
    return [(rng.uniform(-np.pi, np.pi, 2), rng.normal(0.0, 2.0, 2)) for _ in range(25)]


def test_closed_form_coriolis_is_the_christoffel_one(states):
    # guards the test's own closed form: printed terms == Christoffel symbols of D
    for q, v in states:
        np.testing.assert_allclose(closed_form_C(q, v), christoffel_C(q, v), atol=1e-15)
        h = A3 * np.sin(q[1])
        printed = [-h * v[1] ** 2 - 2 * h * v[0] * v[1], h * v[0] ** 2]
        np.testing.assert_allclose(closed_form_C(q, v) @ v, printed, atol=1e-15)


def test_mass_matrix_equals_closed_form(iris, states):
    for q, _ in states:
        np.testing.assert_allclose(iris.mass_matrix(q), closed_form_D(q), rtol=0, atol=1e-12)


def test_coriolis_equals_closed_form(iris, states):
    for q, v in states:
        np.testing.assert_allclose(
            iris.coriolis_matrix(q, v), closed_form_C(q, v), rtol=0, atol=1e-12
        )


def test_gravity_equals_closed_form(iris, states):
    for q, v in states:
        np.testing.assert_allclose(iris.gravity(q), closed_form_G(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            iris.nonlinear_effects(q, v),
            closed_form_C(q, v) @ v + closed_form_G(q),
            rtol=0,
            atol=1e-12,
        )


def test_pinocchio_algorithms_directly(iris, states):
    # the same closed form straight from Pinocchio's crba / computeCoriolisMatrix / gravity
    model, data = iris.model, iris.model.createData()
    for q, v in states:
        np.testing.assert_allclose(pin.crba(model, data, q), closed_form_D(q), atol=1e-12)
        np.testing.assert_allclose(
            pin.computeCoriolisMatrix(model, data, q, v), closed_form_C(q, v), atol=1e-12
        )
        np.testing.assert_allclose(
            pin.computeGeneralizedGravity(model, data, q), closed_form_G(q), atol=1e-12
        )
        a = np.array([0.3, -1.1])
        np.testing.assert_allclose(
            pin.rnea(model, data, q, v, a),
            closed_form_D(q) @ a + closed_form_C(q, v) @ v + closed_form_G(q),
            atol=1e-12,
        )


def test_gravity_is_pinocchio_default(iris):
    np.testing.assert_allclose(iris.gravity_vector, [0.0, 0.0, -9.81])


def test_tool_point_geometry(iris, states):
    # x-z plane, q1 from the horizontal x axis, positive angles lift the arm
    for q, _ in states:
        x = L1 * np.cos(q[0]) + L2 * np.cos(q[0] + q[1])
        z = L1 * np.sin(q[0]) + L2 * np.sin(q[0] + q[1])
        np.testing.assert_allclose(point(iris, "tool", q), [x, 0.0, z], atol=1e-14)


def test_positive_angle_lifts_the_arm(iris):
    assert point(iris, "tool", np.array([0.3, 0.0]))[2] > 0
    assert point(iris, "tool", np.array([0.0, 0.3]))[2] > 0


def test_circle_radius_gives_elbow_60_degrees(iris_system):
    assert IRIS_RADIUS == pytest.approx(np.sqrt(L1**2 + L2**2 + 2 * L1 * L2 * np.cos(Q2_STAR)))
    for q1 in (-np.pi / 2, -0.3, 0.2):
        q2 = iris_system.sigma(np.array([q1]), np.array([0.8]))
        assert q2[0] == pytest.approx(Q2_STAR, abs=1e-10)


def test_constraint_jacobian_closed_form(iris_system):
    # docs/iris.md, the circle: J_c = [0, -2 l1 l2 sin q2], L = [1, 0]^T on the circle
    q = np.array([-np.pi / 2, Q2_STAR])
    kin = iris_system.kinematics(q)
    np.testing.assert_allclose(kin.psi, [0.0], atol=1e-15)
    np.testing.assert_allclose(kin.J, [[0.0, -2 * L1 * L2 * np.sin(Q2_STAR)]], atol=1e-14)
    np.testing.assert_allclose(iris_system.L(q), [[1.0], [0.0]], atol=1e-14)


def test_psi_closed_form(iris_system, states):
    for q, _ in states:
        psi = L1**2 + L2**2 + 2 * L1 * L2 * np.cos(q[1]) - IRIS_RADIUS**2
        np.testing.assert_allclose(iris_system.kinematics(q).psi, [psi], atol=1e-14)


def test_automatic_partition_picks_q1(iris):
    system = fj.ConstrainedRobot(
        iris, fj.Sphere("tool", radius=IRIS_RADIUS), q_ref=np.array([-np.pi / 2, Q2_STAR])
    )
    assert [iris.joint_names[i] for i in system.independent] == ["joint1"]


def test_total_mass_and_lumped_parameters(iris):
    # m1, m2 from docs/iris.md, lumped a4 = m1 lc1 + m2 l1, a5 = m2 lc2
    P = iris.inertial_parameters()
    m1, m2 = P[0], P[10]
    assert m1 == pytest.approx(4.937465838509317, rel=1e-12)
    assert m2 == pytest.approx(1.0, rel=1e-12)
    assert P[1] + m2 * L1 == pytest.approx(A4, rel=1e-12)  # m1 lc1 + m2 l1
    assert P[11] == pytest.approx(A5, rel=1e-12)  # m2 lc2
