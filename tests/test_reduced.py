"""J_c, J_c', sigma, L, L' against finite differences; eqs. (11)-(15) properties."""

import numpy as np
import pytest
from conftest import IRIS_RADIUS, L1, L2, PANDA_Q0, Q2_STAR, UR5_Q0, point

import flexjoint as fj

H = 1e-6  # central-difference step


def ellipsoid_through(frame, X0, with_hessian):
    d0 = np.array([0.2, 0.1, -0.15])
    w = np.array([1.0, 2.0, 0.5])
    w = w / (d0 @ (w * d0))  # X0 lies on it
    c = X0 - d0
    return fj.system.UserConstraint(
        frame,
        fun=lambda X: [(X - c) @ (w * (X - c)) - 1.0],
        grad=lambda X: [2.0 * w * (X - c)],
        hess=(lambda X: [2.0 * np.diag(w)]) if with_hessian else None,
    )


def build(robot, frame, q0, kind):
    X0 = point(robot, frame, q0)
    offset = np.array([0.1, -0.15, 0.2])
    make = {
        "plane": lambda: fj.Plane(frame, point=X0, normal=(0.3, 0.2, 1.0)),
        "sphere": lambda: fj.Sphere(frame, center=X0 + offset, radius=np.linalg.norm(offset)),
        "line": lambda: fj.Line(frame, point=X0, direction=(1.0, 0.5, 0.2)),
        "user": lambda: ellipsoid_through(frame, X0, True),
        "user-fd": lambda: ellipsoid_through(frame, X0, False),
    }
    if kind == "stacked":
        X4 = point(robot, "panda_link4", q0)
        constraints = [
            fj.Plane(frame, point=X0, normal=(0.0, 0.3, 1.0)),
            fj.Sphere("panda_link4", center=X4 + offset, radius=np.linalg.norm(offset)),
        ]
    else:
        constraints = [make[kind]()]
    return fj.ConstrainedRobot(robot, constraints, q_ref=q0)


CASES = [
    ("panda", "plane"),
    ("panda", "sphere"),
    ("panda", "line"),
    ("panda", "user"),
    ("panda", "user-fd"),
    ("panda", "stacked"),
    ("ur5", "plane"),
    ("ur5", "sphere"),
    ("iris", "sphere"),
]


@pytest.fixture(scope="module", params=CASES, ids=["-".join(c) for c in CASES])
def case(request):
    """(system, list of (q, q1', v) on the constraint)."""
    name, kind = request.param
    robot = request.getfixturevalue(name)
    if name == "iris":
        system = request.getfixturevalue("iris_system")
        q0 = np.array([-np.pi / 2, Q2_STAR])
    else:
        q0 = {"panda": PANDA_Q0, "ur5": UR5_Q0}[name]
        system = build(robot, {"panda": "panda_hand_tcp", "ur5": "tool0"}[name], q0, kind)
    rng = np.random.default_rng(11)
    states = []
    for _ in range(3):
        q = system.project(q0 + 0.03 * rng.normal(size=robot.n))
        v1 = rng.normal(size=system.n_free)
        states.append((q, v1, system.L(q) @ v1))
    return system, states


def on_constraint(system, q1, guess):
    return system.full(q1, system.sigma(q1, guess))


def test_projected_configurations_are_on_the_constraint(case):
    system, states = case
    for q, _, v in states:
        kin = system.kinematics(q)
        assert np.abs(kin.psi).max() < 1e-11
        assert np.abs(kin.J @ v).max() < 1e-10 * max(1.0, np.abs(v).max())
        system.check_on_constraint(q, v)


def test_jacobian_by_finite_differences(case):
    system, states = case
    for q, _, _ in states:
        J = system.kinematics(q).J
        fd = np.column_stack(
            [
                (system.kinematics(q + H * e).psi - system.kinematics(q - H * e).psi) / (2 * H)
                for e in np.eye(system.n)
            ]
        )
        np.testing.assert_allclose(J, fd, atol=1e-7 * max(1.0, np.abs(J).max()))


def test_jacobian_time_variation_by_finite_differences(case):
    system, states = case
    rng = np.random.default_rng(2)
    for q, _, v in states:
        for vel in (v, rng.normal(size=system.n)):  # on and off the constraint's tangent
            Jdot = system.kinematics(q, vel).Jdot
            fd = (system.kinematics(q + H * vel).J - system.kinematics(q - H * vel).J) / (2 * H)
            np.testing.assert_allclose(Jdot, fd, atol=1e-6 * max(1.0, np.abs(Jdot).max()))


def test_jacobian_is_the_same_with_and_without_velocity(case):
    system, states = case
    for q, _, v in states:
        a, b = system.kinematics(q), system.kinematics(q, v)
        np.testing.assert_array_equal(a.psi, b.psi)
        np.testing.assert_allclose(a.J, b.J, atol=1e-15)
        assert a.Jdot is None


def test_sigma_and_L_by_finite_differences(case):
    system, states = case
    for q, _, _ in states:
        q1, q2 = q[system.independent], q[system.dependent]
        np.testing.assert_allclose(system.sigma(q1, q2 + 0.01), q2, atol=1e-10)
        L = system.L(q)
        dsigma = np.column_stack(
            [
                (system.sigma(q1 + H * e, q2) - system.sigma(q1 - H * e, q2)) / (2 * H)
                for e in np.eye(system.n_free)
            ]
        )
        np.testing.assert_allclose(L[system.independent], np.eye(system.n_free), atol=0)
        np.testing.assert_allclose(L[system.dependent], dsigma, atol=1e-6)


def test_L_dot_by_finite_differences(case):
    system, states = case
    for q, v1, v in states:
        q1, q2 = q[system.independent], q[system.dependent]
        plus = on_constraint(system, q1 + H * v1, q2)
        minus = on_constraint(system, q1 - H * v1, q2)
        fd = (system.L(plus) - system.L(minus)) / (2 * H)
        L, Ld = system.L_and_Ldot(q, v)
        np.testing.assert_allclose(L, system.L(q), atol=1e-15)
        np.testing.assert_allclose(Ld, fd, atol=1e-6 * max(1.0, np.abs(Ld).max()))


def test_JL_is_zero(case):
    system, states = case
    for q, _, _ in states:
        JL = system.kinematics(q).J @ system.L(q)
        assert np.abs(JL).max() < 1e-12


def test_reduced_skew_symmetry(case):
    # Property 2: L^T (D' - 2C) L is skew, D' by finite differences along v = L v1
    system, states = case
    robot = system.robot
    for q, _, v in states:
        Ddot = (robot.mass_matrix(q + H * v) - robot.mass_matrix(q - H * v)) / (2 * H)
        L = system.L(q)
        N = L.T @ (Ddot - 2 * robot.coriolis_matrix(q, v)) @ L
        np.testing.assert_allclose(N + N.T, 0.0, atol=1e-7 * max(1.0, np.abs(Ddot).max()))


def test_reduced_terms_and_property_2(case):
    # (D L, B = D L' + C L, G) and A' - 2 L^T B = L^T (D' - 2 C) L with A = L^T D L
    system, states = case
    robot = system.robot
    for q, v1, v in states:
        DL, B, G, L, Ld = system.reduced_terms(q, v)
        D, C = robot.mass_matrix(q), robot.coriolis_matrix(q, v)
        np.testing.assert_allclose(DL, D @ L, atol=1e-12)
        np.testing.assert_allclose(B, D @ Ld + C @ L, atol=1e-12)
        np.testing.assert_allclose(G, robot.gravity(q), atol=1e-12)
        q1, q2 = q[system.independent], q[system.dependent]

        def A(qq):
            Lq = system.L(qq)
            return Lq.T @ robot.mass_matrix(qq) @ Lq

        plus = on_constraint(system, q1 + H * v1, q2)
        minus = on_constraint(system, q1 - H * v1, q2)
        Adot = (A(plus) - A(minus)) / (2 * H)
        Ddot = (robot.mass_matrix(q + H * v) - robot.mass_matrix(q - H * v)) / (2 * H)
        lhs = Adot - 2 * L.T @ B
        # eq. (14) drops the skew term L'^T D L - L^T D L' (zero for IRIS, where L' = 0)
        rhs = L.T @ (Ddot - 2 * C) @ L + Ld.T @ D @ L - L.T @ D @ Ld
        np.testing.assert_allclose(lhs, rhs, atol=1e-6)
        np.testing.assert_allclose(lhs + lhs.T, 0.0, atol=1e-6)


# ------------------------------------------------------------------ bad input
def test_unreachable_constraint(iris):
    system = fj.ConstrainedRobot(iris, fj.Sphere("tool", radius=1.0), independent=["joint1"])
    with pytest.raises(fj.system.UnreachableConstraintError) as info:
        system.sigma(np.array([-1.0]), np.array([1.0]))
    msg = str(info.value)
    assert "q1=[-1.0]" in msg and "out of the arm's reach" in msg and "move it closer" in msg
    with pytest.raises(fj.system.UnreachableConstraintError):
        system.project(np.array([0.3, 0.5]))


def test_unreachable_plane_on_panda(panda):
    system = fj.ConstrainedRobot(
        panda, fj.Plane("panda_hand_tcp", point=(3.0, 0, 0), normal=(1, 0, 0))
    )
    with pytest.raises(fj.system.UnreachableConstraintError, match="out of the arm's reach"):
        system.project(PANDA_Q0)


def test_sigma_steps_off_a_singular_guess(iris_system):
    # IRIS's neutral pose has the elbow straight, where dPsi/dq2 = 0
    q2 = iris_system.sigma(np.array([-1.0]))
    assert q2[0] == pytest.approx(Q2_STAR, abs=1e-10)


def test_singular_constraint_jacobian(iris):
    # elbow straight on a circle of radius l1 + l2: J_c = [0, 0]
    system = fj.ConstrainedRobot(iris, fj.Sphere("tool", radius=L1 + L2), independent=["joint1"])
    q = np.array([-np.pi / 2, 0.0])
    assert abs(system.kinematics(q).psi[0]) < 1e-15  # on the constraint, but singular
    with pytest.raises(fj.system.SingularConstraintError) as info:
        system.L(q)
    msg = str(info.value)
    assert "[-1.570796, 0.0]" in msg and "singular" in msg and "straight elbow" in msg
    with pytest.raises(fj.system.SingularConstraintError):
        fj.Plant(system).state(q)


def test_off_constraint_check(iris_system):
    q = np.array([-np.pi / 2, Q2_STAR + 0.01])
    with pytest.raises(fj.system.OffConstraintError) as info:
        iris_system.check_on_constraint(q)
    assert "off the constraint" in str(info.value) and "project" in str(info.value)
    q = np.array([-np.pi / 2, Q2_STAR])
    with pytest.raises(fj.system.OffConstraintError, match="leaves the constraint.*L q1'"):
        iris_system.check_on_constraint(q, np.array([0.0, 1.0]))
    np.testing.assert_allclose(iris_system.project(q + [0.0, 0.05]), q, atol=1e-12)


def test_partition_errors(iris, panda):
    sphere = fj.Sphere("tool", radius=IRIS_RADIUS)
    with pytest.raises(fj.ConstraintError, match="1 distinct joints"):
        fj.ConstrainedRobot(iris, sphere, independent=["joint1", "joint2"])
    with pytest.raises(fj.ConstraintError, match="1 distinct joints"):
        fj.ConstrainedRobot(iris, sphere, independent=[5])
    with pytest.raises(fj.model.UnknownNameError, match="'shoulder'"):
        fj.ConstrainedRobot(iris, sphere, independent=["shoulder"])
    with pytest.raises(fj.ConstraintError, match="leave no free motion"):
        fj.ConstrainedRobot(iris, fj.Line("tool"))
    free = fj.ConstrainedRobot(iris, [])  # no constraint: kappa = 0, every joint free
    assert free.kappa == 0 and free.independent.tolist() == [0, 1]
    assert np.array_equal(free.L(np.zeros(2)), np.eye(2))
    with pytest.raises(fj.ConstraintError, match="not a Constraint"):
        fj.ConstrainedRobot(iris, ["tool"])  # type: ignore[list-item]
    system = fj.ConstrainedRobot(iris, sphere, independent=[0])
    with pytest.raises(fj.ConstraintError, match="q1 must have shape \\(1,\\)"):
        system.sigma(np.zeros(2))
    with pytest.raises(fj.ConstraintError, match="guess for q2 must be 1 finite.*'joint2'"):
        system.sigma(np.zeros(1), np.zeros(3))


def test_automatic_partition_needs_a_regular_q_ref(iris):
    # IRIS's neutral pose has the elbow straight: J_c = 0 there, no partition can be chosen
    with pytest.raises(fj.system.SingularConstraintError) as info:
        fj.ConstrainedRobot(iris, fj.Sphere("tool", radius=IRIS_RADIUS))
    msg = str(info.value)
    assert "q_ref=[0.0, 0.0]" in msg and "lost rank" in msg and "pass q_ref=" in msg


def test_explicit_partition_by_index(iris):
    system = fj.ConstrainedRobot(iris, fj.Sphere("tool", radius=IRIS_RADIUS), independent=[0])
    assert system.independent.tolist() == [0] and system.dependent.tolist() == [1]
    assert system.n_free == 1 and system.kappa == 1
    assert "independent=['joint1']" in repr(system)
    assert system.describe()[0]["type"] == "sphere"


def test_fast_L_and_Ldot_match_the_svd_checked_reference(iris_system) -> None:
    """The hot-path L, L' (no SVD) equal L() (SVD-checked solve) and FD of L."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = iris_system.project(np.array([rng.uniform(-2, 2), 1.0]))
        v = iris_system.L(q) @ rng.normal(size=1)
        J, Jdot, L, Ld = iris_system.reduced_kinematics(q, v)
        assert np.allclose(L, iris_system.L(q), atol=1e-14)
        kin = iris_system.kinematics(q, v)
        assert np.allclose(J, kin.J) and np.allclose(Jdot, kin.Jdot)
        h = 1e-7
        fd = (
            iris_system.L(iris_system.project(q + h * v))
            - iris_system.L(iris_system.project(q - h * v))
        ) / (2 * h)
        assert np.allclose(Ld, fd, atol=1e-6)


def test_fast_path_still_refuses_singular_poses(iris) -> None:
    l1, l2 = 0.18245341614906832, 0.2
    system = fj.ConstrainedRobot(
        iris, fj.Sphere("tool", (0, 0, 0), l1 + l2), independent=["joint1"]
    )
    with pytest.raises(fj.system.SingularConstraintError, match="singular"):
        system.reduced_kinematics(np.array([0.3, 0.0]), np.zeros(2))
