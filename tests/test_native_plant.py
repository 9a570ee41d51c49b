"""The compiled plant, RK4, kinematics and sigma against the Python reference (flexjoint.native)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import IRIS_RADIUS, PANDA_Q0, UR5_Q0, point, require_native
from reference.plant import derivative_reference

import flexjoint as fj
from flexjoint import native
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.plant.integrators import integrate_interval
from flexjoint.system.sigma import sigma_python

RNG = np.random.default_rng(7)


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max(1, max |b|)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    return float(np.max(np.abs(a - b), initial=0.0) / max(1.0, float(np.max(np.abs(b), initial=0))))


def systems(iris, ur5, panda) -> dict[str, tuple[fj.ConstrainedRobot, np.ndarray]]:
    """Constrained robots of every built-in constraint kind, with a start q on them."""
    out = {}
    circle = fj.Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS)
    out["iris-circle"] = (fj.ConstrainedRobot(iris, circle, independent=["joint1"]), None)
    p_ur5 = point(ur5, "tool0", UR5_Q0)
    out["ur5-plane"] = (
        fj.ConstrainedRobot(ur5, fj.Plane("tool0", p_ur5, (0.2, 0.1, 1.0)), q_ref=UR5_Q0),
        UR5_Q0,
    )
    out["ur5-line"] = (
        fj.ConstrainedRobot(ur5, fj.Line("tool0", p_ur5, (1.0, 0.3, 0.0)), q_ref=UR5_Q0),
        UR5_Q0,
    )
    p_pa = point(panda, "panda_hand_tcp", PANDA_Q0)
    both = [
        fj.Sphere("panda_hand_tcp", p_pa + (0.0, 0.0, 0.3), 0.3),
        fj.Plane("panda_link4", point(panda, "panda_link4", PANDA_Q0), (1.0, 0.0, 0.2)),
    ]
    out["panda-sphere+plane"] = (fj.ConstrainedRobot(panda, both, q_ref=PANDA_Q0), PANDA_Q0)
    out["panda-free"] = (fj.ConstrainedRobot(panda, []), PANDA_Q0)
    return out


@pytest.fixture(scope="module")
def cases(iris, ur5, panda):
    require_native()
    out = {}
    for name, (system, q0) in systems(iris, ur5, panda).items():
        q = system.project(np.array([-np.pi / 2, np.pi / 3]) if q0 is None else q0)
        out[name] = (system, q)
    return out


def plants(cases, name: str):
    """The case's system and q, a native and a Python plant, a random state and input."""
    system, q = cases[name]
    fast = fj.Plant(system, backend="native")
    slow = fj.Plant(system, backend="python")
    return system, q, fast, slow, random_state(slow, q), RNG.normal(size=slow.n)


def random_state(plant: fj.Plant, q: np.ndarray) -> np.ndarray:
    """A state near q on (or slightly off) the constraint, with everything moving."""
    n = plant.n
    qq = q + 1e-3 * RNG.normal(size=n)  # slightly off: Baumgarte terms matter
    return np.concatenate(
        [qq, RNG.normal(size=n), qq + 0.01 * RNG.normal(size=n), RNG.normal(size=n)]
    )


@pytest.mark.parametrize(
    "name", ["iris-circle", "ur5-plane", "ur5-line", "panda-sphere+plane", "panda-free"]
)
def test_native_derivative_matches_both_python_paths(cases, name):
    system, q = cases[name]
    fast = fj.Plant(system, backend="native")
    slow = fj.Plant(system, backend="python")
    assert (fast.backend, slow.backend) == ("native", "python")
    for _ in range(5):
        x = random_state(slow, q)
        u = RNG.normal(size=slow.n)
        ref = derivative_reference(slow, x, u) if system.kappa else slow.derivative(x, u)
        assert rel(fast.derivative(x, u), ref) < 1e-12
        assert rel(fast.derivative(x, u), slow.derivative(x, u)) < 1e-12
        assert rel(fast.constraint_force(x), slow.constraint_force(x)) < 1e-11
        assert rel(fast.psi(x[: slow.n]), slow.psi(x[: slow.n])) < 1e-14


@pytest.mark.parametrize("name", ["iris-circle", "ur5-line", "panda-sphere+plane"])
def test_native_rk4_and_measure_match_python(cases, name):
    system, q, fast, slow, x, u = plants(cases, name)
    ref = integrate_interval(lambda y: slow.derivative(y, u), x, 1e-3, max_step=1e-4)
    out = fast.advance(x, u, 1e-3, max_step=1e-4)
    assert rel(out, ref) < 1e-12
    assert np.all(x != out)  # advance returns a new state; x is untouched
    mf, ms = fast.measure(0.5, x, u, rotor=True), slow.measure(0.5, x, u, rotor=True)
    for field in ("q", "dq", "tau_s", "dtau_s", "lam", "qm", "dqm"):
        assert rel(getattr(mf, field), getattr(ms, field)) < 1e-12, field
    # lambda' is a central difference of step 1e-6 s: rounding of lambda is amplified 1e6 times
    assert rel(mf.dlam, ms.dlam) < 1e-7
    assert type(fast.measure(0.5, x, u)) is fj.plant.Measurement


@pytest.mark.parametrize("name", ["iris-circle", "ur5-plane", "ur5-line", "panda-sphere+plane"])
def test_native_kinematics_and_sigma_match_python(cases, name):
    system, q = cases[name]
    kernel = native.native_system(system)
    for _ in range(3):
        qq = q + 0.05 * RNG.normal(size=system.n)
        v = RNG.normal(size=system.n)
        psi, J, Jdot = system.kinematics_tuple(qq, v)
        npsi, nJ, nJdot = kernel.kinematics(qq, v)
        assert rel(npsi, psi) < 1e-14 and rel(nJ, J) < 1e-13 and rel(nJdot, Jdot) < 1e-13
        status, J2, Jdot2, L, Ld = kernel.reduced_kinematics(qq, v)
        assert status == native.codes.code("Status", "OK")
        for a, b in zip((J2, Jdot2, L, Ld), system.reduced_kinematics(qq, v), strict=True):
            assert rel(a, b) < 1e-12
        q1 = qq[system.independent]
        guess = qq[system.dependent]
        py_q2, res, _ = sigma_python(system, q1, guess.copy(), 1e-12, 50)
        assert res < 1e-12
        assert rel(system.sigma(q1, guess), py_q2) < 1e-10
        assert (
            np.max(np.abs(system.kinematics(system.full(q1, system.sigma(q1, guess))).psi)) < 1e-12
        )


def test_native_sigma_reports_unreachable_like_python(iris, cases):
    system, _ = cases["iris-circle"]
    far = fj.ConstrainedRobot(iris, fj.Sphere("tool", (0.0, 0.0, 0.0), 2.0), independent=["joint1"])
    with pytest.raises(fj.system.UnreachableConstraintError, match="out of the arm's reach"):
        far.sigma(np.array([0.1]), np.array([0.3]))
    slow = fj.ConstrainedRobot(
        iris, fj.Sphere("tool", (0.0, 0.0, 0.0), 2.0), independent=["joint1"], backend="python"
    )
    with pytest.raises(fj.system.UnreachableConstraintError, match="out of the arm's reach"):
        slow.sigma(np.array([0.1]), np.array([0.3]))
    assert far._kernel() is not None and slow._kernel() is None


def test_native_simulation_matches_python(cases):
    system, q = cases["iris-circle"]
    runs = []
    for backend in ("native", "python"):
        plant = fj.Plant(system, backend=backend)
        x0 = plant.state(q)
        runs.append(
            fj.simulate(
                plant, fj.ConstantTorque(plant.robot.gravity(q) + 0.2, 1), x0, 0.02, progress=False
            )
        )
    for name in ("q", "dq", "qm", "dqm", "tau_s", "lam", "psi"):
        assert rel(runs[0].signals[name], runs[1].signals[name]) < 1e-11, name


def test_backend_choice_and_errors(iris):
    require_native()
    user = fj.system.UserConstraint(
        "tool", fun=lambda X: np.array([X @ X - 0.1]), grad=lambda X: 2 * X[None]
    )
    system = fj.ConstrainedRobot(iris, user, independent=["joint1"])
    assert fj.Plant(system).backend == "python"  # auto falls back
    with pytest.raises(native.NativeUnavailableError, match="UserConstraint"):
        fj.Plant(system, backend="native")
    with pytest.raises(fj.FlexJointError, match="unknown backend 'fast'.*auto"):
        fj.Plant(system, backend="fast")
    assert native.unsupported_reason(system) is not None
    circle = fj.ConstrainedRobot(
        iris, fj.Sphere("tool", (0, 0, 0), IRIS_RADIUS), independent=["joint1"]
    )
    assert native.unsupported_reason(circle) is None
    assert fj.Plant(circle).backend == "native"


@pytest.mark.parametrize("name", ["iris-circle", "panda-sphere+plane", "panda-free"])
def test_native_rk8_matches_python_and_a_fine_rk4(cases, name):
    system, q, fast, slow, x, u = plants(cases, name)
    ref = integrate_interval(lambda y: slow.derivative(y, u), x, 1e-3, method="rk8", max_step=5e-4)
    out = fast.advance(x, u, 1e-3, method="rk8", max_step=5e-4)
    assert rel(out, ref) < 1e-12
    assert rel(slow.advance(x, u, 1e-3, method="rk8", max_step=5e-4), ref) == 0.0
    fine = fast.advance(x, u, 1e-3, max_step=1e-5)
    assert rel(out, fine) < 1e-7
    assert rel(out, x) > 1e-6  # it moved


@pytest.mark.parametrize("name", ["iris-circle", "panda-sphere+plane"])
def test_dopri5_native_and_scipy_agree_with_a_fine_rk4(cases, name):
    system, q, fast, slow, x, u = plants(cases, name)
    fine = fast.advance(x, u, 1e-3, max_step=1e-5)
    native_dp = fast.advance(x, u, 1e-3, method="dopri5")
    scipy_dp = slow.advance(x, u, 1e-3, method="dopri5")
    assert rel(native_dp, fine) < 1e-8
    assert rel(scipy_dp, fine) < 1e-8
    assert rel(native_dp, x) > 1e-6  # it moved


def test_dopri5_simulation_matches_rk4(cases):
    system, q = cases["iris-circle"]
    plant = fj.Plant(system, backend="native")
    ctrl = fj.ConstantTorque(plant.robot.gravity(q) + 0.2, 1)
    logs = [
        fj.simulate(plant, ctrl, plant.state(q), 0.3, integrator=m, progress=False)
        for m in ("rk4", "dopri5")
    ]
    assert logs[1].metadata["integrator"] == "dopri5"
    assert rel(logs[0].signals["q"], logs[1].signals["q"]) < 1e-9
    assert rel(logs[0].signals["lam"], logs[1].signals["lam"]) < 1e-7


def test_sigma_path_matches_sigma_one_by_one(cases, iris):
    system, q = cases["iris-circle"]
    Q1 = q[0] + np.linspace(0.0, 1.2, 40)[:, None]
    guess = q[system.dependent]
    expected, g = [], guess.copy()
    for q1 in Q1:
        g = system.sigma(q1, g)
        expected.append(g)
    assert rel(system.sigma_path(Q1, guess), np.array(expected)) < 1e-12
    slow = fj.ConstrainedRobot(iris, system.constraints, independent=["joint1"], backend="python")
    assert rel(slow.sigma_path(Q1, guess), np.array(expected)) < 1e-10
    far = fj.ConstrainedRobot(iris, fj.Sphere("tool", (0, 0, 0), 2.0), independent=["joint1"])
    with pytest.raises(fj.system.UnreachableConstraintError, match="out of the arm's reach"):
        far.sigma_path(np.array([[0.1], [5.0]]), np.array([0.3]))


def test_reference_full_configurations_match_one_by_one(cases):
    system, q = cases["iris-circle"]
    traj = Polynomial([-np.pi / 2], [np.deg2rad(10.0)], 2.0)
    ref = ConstrainedReference(system, traj, 10.0, q_guess=q)
    times = np.linspace(0.0, 2.5, 51)
    one = np.array([ref.full_configuration(float(t)) for t in times])
    ref.reset()
    assert rel(ref.full_configurations(times), one) < 1e-12


def test_constrained_robot_copies_and_pickles_without_its_kernel(cases):
    import copy
    import pickle

    system, q = cases["iris-circle"]
    system.sigma(q[system.independent], q[system.dependent])  # builds the kernel
    assert system._kernel() is not None
    for other in (copy.deepcopy(system), pickle.loads(pickle.dumps(system))):
        assert other._native is None
        assert rel(other.sigma(q[:1], q[1:] + 0.01), system.sigma(q[:1], q[1:] + 0.01)) < 1e-14


@pytest.mark.parametrize("name", ["iris-circle", "ur5-line", "panda-free"])
def test_measure_and_psi_match_python(cases, name):
    system, q, fast, slow, x, u = plants(cases, name)
    (mf, pf), (ms, ps) = fast.measure_and_psi(0.1, x, u), slow.measure_and_psi(0.1, x, u)
    assert pf.shape == (system.kappa,)
    assert rel(pf, ps) < 1e-14 and rel(pf, slow.psi(x[: slow.n])) < 1e-14
    assert rel(mf.lam, ms.lam) < 1e-11


@pytest.mark.parametrize("backend", ["native", "python"])
def test_bad_shapes_give_a_simulation_error(cases, backend):
    system, q = cases["iris-circle"]
    plant = fj.Plant(system, backend=backend)
    x, u = plant.state(q), np.zeros(2)
    for call in (
        lambda: plant.derivative(x[:3], u),
        lambda: plant.derivative(x, u[:1]),
        lambda: plant.measure(0.0, x[:5], u),
    ):
        with pytest.raises(fj.SimulationError, match=r"shape \(8,\).*shape \(2,\)"):
            call()
    with pytest.raises(fj.SimulationError, match=r"shape \(8,\)"):
        plant.advance(x[:3], u, 1e-3)
    with pytest.raises(fj.SimulationError, match=r"q must have shape \(2,\)"):
        plant.psi(q[:1])
