"""The constrained flexible-joint plant: KKT, energy, drift, step size, sensors.

Every test runs on both backends (the ``backend`` fixture) and checks that the
backend it asked for is the one that ran.
"""

import numpy as np
import pytest
from conftest import (
    IRIS_RADIUS,
    L1,
    L2,
    PANDA_Q0,
    Q2_STAR,
    SLOW_ON_PYTHON,
    UR5_Q0,
    point,
    zero_damping,
)
from reference.plant import derivative_reference, link_dynamics_reference
from scipy.integrate import cumulative_simpson

import flexjoint as fj
from flexjoint.plant.integrators import rk4_step

Q_START = np.array([-np.pi / 2, Q2_STAR])  # docs/scenario.md: the start on the circle


def checked(plant, backend):
    """``plant``, after checking that ``backend`` is what computes its dynamics."""
    assert plant.backend == backend
    return plant


def iris_plant(robot, backend):
    system = fj.ConstrainedRobot(robot, fj.Sphere("tool", radius=IRIS_RADIUS), independent=[0])
    return checked(fj.Plant(system, backend=backend), backend)


def at_rest_with_spring_torque(plant, q, tau_s):
    """A state at ``q`` with ``q' = 0`` whose springs give ``tau_s`` (n,) [N m]."""
    return plant.state(q, qm=q + tau_s / plant.robot.stiffness)


def arm_constraints(robot, frame, q0, kind="plane"):
    X0 = point(robot, frame, q0)
    if kind == "plane":
        constraints = [fj.Plane(frame, point=X0, normal=(0.2, 0.1, 1.0))]
    elif kind == "sphere":
        off = np.array([0.1, -0.15, 0.2])
        constraints = [fj.Sphere(frame, center=X0 + off, radius=np.linalg.norm(off))]
    elif kind == "line":
        constraints = [fj.Line(frame, point=X0, direction=(1.0, 0.5, 0.2))]
    else:  # user-defined ellipsoid (generic hot path) stacked with a plane on another link
        c, w = X0 - [0.2, 0.1, -0.15], np.array([12.0, 20.0, 6.0])
        constraints = [
            fj.system.UserConstraint(
                frame,
                fun=lambda X: [(X - c) @ (w * (X - c)) - (X0 - c) @ (w * (X0 - c))],
                grad=lambda X: [2 * w * (X - c)],
            ),
            fj.Plane("panda_link4", point=point(robot, "panda_link4", q0), normal=(0, 1, 0)),
        ]
    return fj.ConstrainedRobot(robot, constraints, q_ref=q0)


def arm_plant(robot, frame, q0, kind, backend):
    system = arm_constraints(robot, frame, q0, kind)
    return checked(fj.Plant(system, backend=backend), backend)


def states_of(log):
    return np.column_stack([log.q, log.dq, log.qm, log.dqm])


def run(plant, x0, duration, max_step=1e-4, u=None):
    u = np.zeros(plant.n) if u is None else u
    controller = fj.ConstantTorque(u, kappa=plant.kappa)
    return fj.simulate(plant, controller, x0, duration, max_step=max_step, progress=False)


def energy_check(plant, log):
    """(max |E(t) - E(0)|, energy scale = max link + rotor kinetic energy) [J]."""
    X = states_of(log)
    r, n = plant.robot, plant.n
    E = np.array([plant.energy(x) for x in X])
    kinetic = [
        r.kinetic_energy(x[:n], x[n : 2 * n]) + 0.5 * x[3 * n :] @ (r.rotor_inertia * x[3 * n :])
        for x in X
    ]
    return np.abs(E - E[0]).max(), max(kinetic)


# ------------------------------------------------------------- fast == reference
@pytest.mark.parametrize("kind", ["iris", "plane", "sphere", "line", "stacked"])
def test_fast_derivative_equals_reference(kind, iris, panda, backend):
    if kind == "stacked" and backend == "native":
        # a UserConstraint has no closed form for the kernels: refused, never a silent fallback
        system = arm_constraints(panda, "panda_hand_tcp", PANDA_Q0, kind)
        with pytest.raises(fj.native.NativeUnavailableError, match="UserConstraint"):
            fj.Plant(system, backend=backend)
        return
    plant = (
        iris_plant(iris, backend)
        if kind == "iris"
        else arm_plant(panda, "panda_hand_tcp", PANDA_Q0, kind, backend)
    )
    system, n = plant.system, plant.n
    q0 = Q_START if kind == "iris" else PANDA_Q0
    rng = np.random.default_rng(4)
    for i in range(6):
        q = system.project(q0 + 0.03 * rng.normal(size=n))
        v = system.L(q) @ rng.normal(size=system.n_free)
        if i % 2:  # off the constraint: the stabilisation terms matter
            q, v = q + 1e-3 * rng.normal(size=n), v + 0.1 * rng.normal(size=n)
        x = np.concatenate([q, v, q + 0.01 * rng.normal(size=n), rng.normal(size=n)])
        u = rng.normal(size=n)
        fast, ref = plant.derivative(x, u), derivative_reference(plant, x, u)
        np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
        tau = plant.robot.stiffness * (x[2 * n : 3 * n] - q)
        (a, lam), (a_ref, lam_ref) = (
            plant.link_dynamics(q, v, tau),
            link_dynamics_reference(plant, q, v, tau),
        )
        np.testing.assert_allclose(lam, lam_ref, rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(plant.constraint_force(x), lam_ref, rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(a, a_ref, rtol=0, atol=1e-12 * np.abs(a_ref).max())


def test_derivative_results_are_not_aliased(iris, backend):
    # Pinocchio returns views into its data for some outputs; results must be copies
    plant = iris_plant(iris, backend)
    x1, x2 = plant.state(Q_START), plant.state(Q_START, iris_system_velocity(plant, 2.0))
    x1[4:6] += 0.05
    lam1 = plant.constraint_force(x1)
    d1 = plant.derivative(x1, np.zeros(2))
    keep_lam, keep_d = lam1.copy(), d1.copy()
    plant.constraint_force(x2)
    plant.derivative(x2, np.ones(2))
    np.testing.assert_array_equal(lam1, keep_lam)
    np.testing.assert_array_equal(d1, keep_d)


def iris_system_velocity(plant, q1dot):
    return plant.system.L(Q_START) @ np.array([q1dot])


# ------------------------------------------------------------------ KKT physics
def test_kkt_equations_hold(panda, backend):
    plant = arm_plant(panda, "panda_hand_tcp", PANDA_Q0, "sphere", backend)
    system, r, n, w = plant.system, plant.robot, plant.n, plant.stabilization
    rng = np.random.default_rng(9)
    q = PANDA_Q0 + 1e-3 * rng.normal(size=n)  # slightly off: Baumgarte terms active
    v = rng.normal(size=n)
    tau = rng.normal(size=n) * 5
    x = np.concatenate([q, v, q + tau / r.stiffness, np.zeros(n)])
    a, lam = plant.derivative(x, np.zeros(n))[n : 2 * n], plant.constraint_force(x)
    kin = system.kinematics(q, v)
    # eq. (1) with f = J_c^T lambda on the right-hand side, and Panda's URDF damping
    # (0.003 N m s/rad, no Coulomb friction: docs/friction.md) on the left
    assert np.array_equal(r.model.friction, np.zeros(n))
    lhs = r.mass_matrix(q) @ a + r.coriolis_matrix(q, v) @ v + r.gravity(q) + 0.003 * v
    np.testing.assert_allclose(lhs, tau + kin.J.T @ lam, atol=1e-9)
    # Psi'' + 2 w Psi' + w^2 Psi = 0
    psi_dd = kin.J @ a + kin.Jdot @ v
    np.testing.assert_allclose(psi_dd + 2 * w * (kin.J @ v) + w**2 * kin.psi, 0.0, atol=1e-9)


def test_static_equilibrium_gives_zero_force(iris, backend):
    # docs/scenario.md: springs at static gravity equilibrium, lambda starts near 0
    plant = iris_plant(iris, backend)
    x0 = plant.state(Q_START)
    np.testing.assert_allclose(x0[4:6], Q_START + iris.gravity(Q_START) / iris.stiffness)
    np.testing.assert_allclose(plant.constraint_force(x0), [0.0], atol=1e-12)
    np.testing.assert_allclose(plant.derivative(x0, iris.gravity(Q_START)), 0.0, atol=1e-12)


def test_constraint_force_is_the_multiplier_of_phi(iris, backend):
    # eq. (1) at rest: G = tau_s + J_c^T lambda, so with tau_s = G - J_c^T lambda0 the arm
    # stays put and lambda = lambda0
    plant = iris_plant(iris, backend)
    lam0 = 10.0
    Jc = np.array([0.0, -2 * L1 * L2 * np.sin(Q2_STAR)])  # docs/iris.md: the circle
    tau = iris.gravity(Q_START) - Jc * lam0
    x = at_rest_with_spring_torque(plant, Q_START, tau)
    a, lam = plant.derivative(x, np.zeros(2))[2:4], plant.constraint_force(x)
    np.testing.assert_allclose(lam, [lam0], rtol=1e-12)
    np.testing.assert_allclose(a, 0.0, atol=1e-12)
    # the normal force on the tool, 2 r lambda = 6.63 N (docs/iris.md)
    assert 2 * IRIS_RADIUS * lam[0] == pytest.approx(6.6266, abs=1e-4)


def test_rotor_equation(iris, backend):
    plant = iris_plant(iris, backend)
    x = plant.state(Q_START, qm=Q_START + 0.1, vm=np.array([0.5, -0.3]))
    u = np.array([0.7, -0.2])
    am = plant.derivative(x, u)[6:]
    tau = iris.stiffness * 0.1
    np.testing.assert_allclose(
        am, (u - iris.rotor_damping * x[6:] - tau) / iris.rotor_inertia, rtol=1e-13
    )


# --------------------------------------------------------- long runs (u = 0)
@pytest.fixture(scope="module")
def iris_free(backend):
    """10 s of the undamped IRIS arm, u = 0, from the paper's start with q1' = 1 rad/s."""
    plant = iris_plant(zero_damping(fj.load_iris()), backend)
    x0 = plant.state(Q_START, iris_system_velocity(plant, 1.0))
    return plant, x0, run(plant, x0, 10.0)


@SLOW_ON_PYTHON
def test_energy_conserved_on_the_circle(iris_free):
    plant, _, log = iris_free
    assert len(log) == 10001 and log.t[-1] == pytest.approx(10.0)
    assert np.ptp(log.q[:, 0]) > 0.3  # it really moves
    drift, scale = energy_check(plant, log)
    assert scale > 0.05
    assert drift < 1e-10 * scale


@SLOW_ON_PYTHON
def test_constraint_drift_over_10_s(iris_free):
    plant, _, log = iris_free
    assert np.abs(log.psi).max() < 1e-8
    velocity_drift = max(
        abs(plant.system.kinematics(q).J @ v).max() for q, v in zip(log.q, log.dq, strict=True)
    )
    assert velocity_drift < 1e-8
    assert np.abs(log.lam).max() > 1.0  # the constraint works for its living


@SLOW_ON_PYTHON
def test_halving_the_step_changes_nothing_material(iris_free):
    plant, x0, log = iris_free
    half = run(plant, x0, 2.0, max_step=5e-5)
    rows = len(half)
    np.testing.assert_allclose(half.q, log.q[:rows], atol=1e-10)
    np.testing.assert_allclose(half.qm, log.qm[:rows], atol=1e-10)
    np.testing.assert_allclose(half.lam, log.lam[:rows], atol=1e-7 * np.abs(log.lam).max())


@SLOW_ON_PYTHON
def test_doubling_the_step_over_10_s(iris_free):
    plant, x0, log = iris_free
    coarse = run(plant, x0, 10.0, max_step=2e-4)
    np.testing.assert_allclose(coarse.q, log.q, atol=1e-8)
    np.testing.assert_allclose(coarse.lam, log.lam, atol=1e-6 * np.abs(log.lam).max())


@SLOW_ON_PYTHON
def test_damping_dissipates_what_the_power_balance_says(iris, backend):
    # dE/dt = u . q_m' - q_m'^T B_m q_m' (the constraint does no work)
    plant = iris_plant(iris, backend)
    x0 = plant.state(Q_START, iris_system_velocity(plant, 1.0))
    u = np.array([0.4, -0.3])
    log = run(plant, x0, 1.0, u=u)
    E = np.array([plant.energy(x) for x in states_of(log)])
    power = log.dqm @ u - (log.dqm**2) @ iris.rotor_damping
    work = cumulative_simpson(power, x=log.t, initial=0.0)
    np.testing.assert_allclose(E - E[0], work, atol=1e-5 * np.abs(work).max())
    assert np.abs(work).max() > 0.1


@pytest.mark.parametrize(
    ("name", "frame", "q0"), [("panda", "panda_hand_tcp", PANDA_Q0), ("ur5", "tool0", UR5_Q0)]
)
def test_energy_and_drift_on_a_plane(name, frame, q0, backend):
    plant = arm_plant(zero_damping(fj.load_example_robot(name)), frame, q0, "plane", backend)
    v1 = np.linspace(-1.0, 1.0, plant.system.n_free)
    x0 = plant.state(q0, plant.system.L(q0) @ v1)
    log = run(plant, x0, 0.3)
    drift, scale = energy_check(plant, log)
    assert scale > 1.0
    assert drift < 1e-8 * scale
    assert np.abs(log.psi).max() < 1e-8


# ------------------------------------------------------------------ sensors, setup
def test_measurement(iris, backend):
    plant = iris_plant(iris, backend)
    x = plant.state(Q_START, iris_system_velocity(plant, 0.8), vm=np.array([0.3, 0.1]))
    u = np.array([0.5, 0.2])
    m = plant.measure(0.25, x, u)
    assert isinstance(m, fj.plant.Measurement) and not isinstance(m, fj.plant.RotorMeasurement)
    assert m.t == 0.25
    np.testing.assert_array_equal(m.q, x[:2])
    np.testing.assert_allclose(m.tau_s, iris.stiffness * (x[4:6] - x[:2]))
    np.testing.assert_allclose(m.dtau_s, iris.stiffness * (x[6:] - x[2:4]))
    np.testing.assert_allclose(m.lam, plant.constraint_force(x))
    # lambda' against lambda along the integrated motion (central difference in time)
    h = 1e-5
    f = lambda y: plant.derivative(y, u)  # noqa: E731
    later, earlier = rk4_step(f, x, h), rk4_step(f, x, -h)
    fd = (plant.constraint_force(later) - plant.constraint_force(earlier)) / (2 * h)
    np.testing.assert_allclose(m.dlam, fd, rtol=1e-5)
    rotor = plant.measure(0.0, x, u, rotor=True)
    np.testing.assert_array_equal(rotor.qm, x[4:6])
    np.testing.assert_array_equal(rotor.dqm, x[6:])


def test_start_off_the_constraint(iris, backend):
    plant = iris_plant(iris, backend)
    with pytest.raises(fj.system.OffConstraintError) as info:
        plant.state(np.array([-np.pi / 2, 1.2]))
    msg = str(info.value)
    assert "[-1.570796, 1.2]" in msg and "off the constraint" in msg and "project" in msg
    with pytest.raises(fj.system.OffConstraintError, match="leaves the constraint"):
        plant.state(Q_START, np.array([0.0, 0.5]))
    with pytest.raises(fj.RobotModelError, match="qm must have shape"):
        plant.state(Q_START, qm=np.zeros(3))


def test_plant_setup_errors(iris, backend):
    system = iris_plant(iris, backend).system
    with pytest.raises(fj.SimulationError, match="stabilization.*-1"):
        fj.Plant(system, stabilization=-1.0, backend=backend)
    plant = checked(fj.Plant(system, backend=backend), backend)
    with pytest.raises(fj.SimulationError, match="\\(8,\\)"):
        plant.check_state(np.zeros(7))
    x = np.arange(8.0)
    s = plant.split(x)
    np.testing.assert_array_equal(np.concatenate([s.q, s.v, s.qm, s.vm]), x)


@SLOW_ON_PYTHON
def test_energy_conserved_without_a_constraint(backend):
    """The same undamped arm with no constraint (kappa = 0, ABA): energy is conserved too."""
    robot = zero_damping(fj.load_iris())
    plant = checked(fj.Plant(fj.ConstrainedRobot(robot, []), backend=backend), backend)
    assert plant.kappa == 0
    x0 = plant.state(Q_START, np.array([1.0, -0.5]))
    x = x0.copy()
    x[2:4] += 0.05  # spring deflection
    np.testing.assert_allclose(
        plant.derivative(x, np.zeros(2)), derivative_reference(plant, x, np.zeros(2)), atol=1e-12
    )
    log = run(plant, x, 5.0)
    assert log.lam.shape == (len(log), 0)
    assert np.ptp(log.q[:, 1]) > 0.3  # the elbow moves freely now
    drift, scale = energy_check(plant, log)
    assert scale > 0.05
    assert drift < 1e-10 * scale
