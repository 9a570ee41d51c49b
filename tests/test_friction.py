"""Joint friction (flexjoint.model.friction, docs/friction.md): the smooth functions, the drive
field and sidecar, the URDF switch, the plant's equations, the energy it dissipates,
both backends, and the motion stage's compensation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.exceptions import DriveError
from flexjoint.model.friction import (
    LINK_WIDTH,
    Friction,
    link_friction_torque,
    stribeck_torque,
)

FRICTION = Friction(coulomb=0.3, static=0.5, stribeck_velocity=0.2, width=0.02)


# ------------------------------------------------------------- the functions
def test_stribeck_torque_against_its_formula_and_limits() -> None:
    v = np.array([-3.0, -0.1, 0.0, 0.01, 0.2, 5.0])
    Fc, Fs, vs, w = 0.3, 0.5, 0.2, 0.02
    # the formula, written out entry by entry
    expected = [(Fc + (Fs - Fc) * np.exp(-((x / vs) ** 2))) * np.tanh(x / w) for x in v]
    assert np.allclose(FRICTION.torque(v), expected, rtol=1e-15, atol=0)
    assert FRICTION.torque(0.0) == 0.0
    assert np.allclose(FRICTION.torque(-v), -FRICTION.torque(v), rtol=0, atol=0)  # odd
    # far from zero: the Coulomb level times sign(v); near v_s >> w: about the static level
    assert abs(FRICTION.torque(50.0) - Fc) < 1e-12
    assert abs(FRICTION.torque(-50.0) + Fc) < 1e-12
    near = Friction(0.3, 0.5, stribeck_velocity=100.0, width=1e-6).torque(1e-3)
    assert abs(near - 0.5) < 1e-9
    # slope at zero: F_s / w (tanh'(0) = 1)
    h = 1e-9
    assert FRICTION.torque(h) / h == pytest.approx(Fs / w, rel=1e-6)
    # without a Stribeck peak it is the link-side form without damping
    flat = Friction(coulomb=0.3, width=0.02)
    assert flat.static == 0.3
    assert np.allclose(flat.torque(v), 0.3 * np.tanh(v / 0.02), rtol=1e-15, atol=0)
    assert np.allclose(stribeck_torque(v, Fc, Fs, vs, w), FRICTION.torque(v), rtol=0, atol=0)


def test_link_friction_torque_is_viscous_plus_smoothed_coulomb() -> None:
    v = np.array([-1.0, 0.0, 0.05, 2.0])
    d, fc = np.array([0.1, 0.2, 0.3, 0.4]), np.array([1.0, 0.0, 2.0, 0.5])
    got = link_friction_torque(v, d, fc, 0.1)
    assert np.array_equal(got, d * v + fc * np.tanh(v / 0.1))
    assert LINK_WIDTH == 1.0


def test_default_friction_is_zero() -> None:
    f = Friction()
    assert f.is_zero and f.coulomb == 0.0 and f.static == 0.0
    assert np.array_equal(f.torque(np.array([-1.0, 2.0])), np.zeros(2))
    assert fj.JointDrive(1.0, 0.0, 10.0).friction == Friction()


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"coulomb": -0.1}, "coulomb must be finite and >= 0, got -0.1"),
        ({"coulomb": float("nan")}, "coulomb must be finite"),
        ({"coulomb": 0.5, "static": 0.2}, "static level 0.2 N m is below the Coulomb level"),
        ({"static": -1.0}, "static must be finite and >= 0, got -1.0"),
        ({"width": 0.0}, "width must be finite and > 0, got 0.0"),
        ({"width": -0.01}, "width must be finite and > 0, got -0.01"),
        ({"stribeck_velocity": 0.0}, "stribeck_velocity must be finite and > 0, got 0.0"),
        ({"coulomb": "a lot"}, "coulomb must be a number, got 'a lot'"),
    ],
)
def test_bad_friction_is_refused_naming_the_value(kwargs: dict, words: str) -> None:
    with pytest.raises(DriveError, match=words.replace("(", r"\(")):
        Friction(**kwargs)


def test_a_drive_needs_a_friction_object() -> None:
    with pytest.raises(DriveError, match="must be a flexjoint.model.friction.Friction, got 0.5"):
        fj.JointDrive(1.0, 0.0, 10.0, friction=0.5)  # type: ignore[arg-type]


# ----------------------------------------------------------------- sidecar
def test_sidecar_round_trip_keeps_friction_and_limits(tmp_path) -> None:
    drives = fj.Drives.of(
        {
            "a": fj.JointDrive(0.1, 0.2, 100.0, friction=FRICTION, torque_limit=12.5),
            "b": fj.JointDrive(0.3, 0.0, 200.0),
        }
    )
    path = tmp_path / "arm.drives.toml"
    drives.save(path)
    assert fj.Drives.load(path) == drives


def test_sidecar_reads_friction_tables_and_motor_limits(tmp_path) -> None:
    path = tmp_path / "x.drives.toml"
    path.write_text(
        "[joints.a]\nmotor_inertia = 1e-4\ngear_ratio = 100.0\nstiffness = 1000.0\n"
        "motor_torque_limit = 0.5\n[joints.a.friction]\ncoulomb = 0.2\nwidth = 0.05\n"
    )
    d = fj.Drives.load(path)["a"]
    assert d.torque_limit == 50.0  # 100 x 0.5 N m at the link side
    assert d.friction == Friction(coulomb=0.2, static=0.2, width=0.05)
    path.write_text("[joints.a]\ninertia = 1.0\nstiffness = 10.0\n[joints.a.friction]\nmu = 1\n")
    with pytest.raises(DriveError, match=r"joints.a.friction has unknown keys \['mu'\]"):
        fj.Drives.load(path)
    path.write_text("[joints.a]\ninertia = 1.0\nstiffness = 10.0\ntorque_limit = -3.0\n")
    with pytest.raises(DriveError, match="torque_limit must be > 0 .* got -3.0"):
        fj.Drives.load(path)


# ------------------------------------------------------------ URDF friction
def test_urdf_friction_reaches_the_robot_and_the_switch_removes_it(panda) -> None:
    assert np.array_equal(panda.link_damping, np.full(7, 0.003))  # Panda's <dynamics damping>
    assert panda.has_link_friction
    off = panda.with_urdf_friction(False)
    assert not off.has_link_friction and np.array_equal(off.link_damping, np.zeros(7))
    assert np.array_equal(panda.model.damping, np.full(7, 0.003))  # the original is intact
    # copies (the controller's own model) keep the choice
    assert not off.with_drives(off.drives).has_link_friction
    assert not off.scaled(1.2).has_link_friction
    assert panda.with_drives(panda.drives).has_link_friction


def friction_arm(coulomb: float = 0.4, damping: float = 0.2) -> fj.FlexibleJointRobot:
    """IRIS with link damping and Coulomb friction in its model and motor friction."""
    iris = fj.load_iris()
    model = pin.Model(iris.model)
    model.damping[:] = [damping, 0.5 * damping]
    model.friction[:] = [coulomb, 0.5 * coulomb]
    drives = fj.Drives(
        tuple(
            (n, fj.JointDrive(d.inertia, d.damping, d.stiffness, friction=FRICTION))
            for n, d in iris.drives.joints
        )
    )
    return fj.FlexibleJointRobot(model, drives, name="iris-friction")


def test_the_plant_equations_with_friction(backend: str) -> None:
    """Link: tau_s - tau_fl(q') in the KKT system; rotor: u - B_m q_m' - tau_fm(q_m') - tau_s."""
    robot = friction_arm()
    clean = robot.with_urdf_friction(False).with_drives(
        fj.Drives(
            tuple(
                (n, fj.JointDrive(d.inertia, d.damping, d.stiffness))
                for n, d in robot.drives.joints
            )
        )
    )
    sphere = fj.Sphere("tool", (0, 0, 0), 0.3313305483867716)
    q0 = np.array([-np.pi / 2, np.pi / 3])
    pf = fj.Plant(fj.ConstrainedRobot(robot, sphere, q_ref=q0), backend=backend)
    p0 = fj.Plant(fj.ConstrainedRobot(clean, sphere, q_ref=q0), backend="python")
    assert pf.backend == backend
    rng = np.random.default_rng(3)
    sys0 = p0.system
    for _ in range(3):
        q, v = q0, sys0.L(q0) @ rng.normal(size=1)
        x = np.concatenate([q, v, q + rng.normal(size=2) * 0.05, rng.normal(size=2)])
        u = rng.normal(size=2)
        xd = pf.derivative(x, u)
        n = 2
        tau_s = robot.stiffness * (x[2 * n : 3 * n] - q)
        tau_fl = np.array([0.2, 0.1]) * v + np.array([0.4, 0.2]) * np.tanh(v / LINK_WIDTH)
        a_ref, _ = p0.link_dynamics(q, v, tau_s - tau_fl)
        vm = x[3 * n :]
        am_ref = (u - robot.rotor_damping * vm - FRICTION.torque(vm) - tau_s) / robot.rotor_inertia
        assert np.allclose(xd[n : 2 * n], a_ref, rtol=1e-10, atol=1e-10)
        assert np.allclose(xd[3 * n :], am_ref, rtol=1e-12, atol=1e-12)


def test_friction_dissipates_energy_at_the_stated_rate(backend: str) -> None:
    """dE/dt = u.q_m' - q_m'.B_m q_m' - q_m'.tau_fm(q_m') - q'.tau_fl(q'), by differences of E."""
    robot = friction_arm()
    plant = fj.Plant(fj.ConstrainedRobot(robot, []), backend=backend)  # free: lambda does no work
    assert plant.backend == backend
    q = np.array([0.3, -0.4])
    x = np.concatenate([q, [0.8, -0.5], q + 0.02, [0.4, 0.9]])
    u = np.array([0.3, -0.2])
    n, h = 2, 1e-5

    def rate(y: np.ndarray) -> float:
        v, vm = y[n : 2 * n], y[3 * n :]
        return float(
            u @ vm
            - vm @ (robot.rotor_damping * vm)
            - vm @ FRICTION.torque(vm)
            - v @ robot.link_friction(v)
        )

    errors, rates = [], []
    for _ in range(20):
        x = plant.advance(x, u, 5e-3, max_step=1e-4)
        xp = plant.advance(x, u, h, max_step=h / 4)
        dE = (plant.energy(xp) - plant.energy(x)) / h  # the trapezoid rule is second order
        errors.append(abs(dE - 0.5 * (rate(x) + rate(xp))))
        rates.append(abs(rate(x)))
    assert max(rates) > 0.1  # friction and the input do work
    assert max(errors) < 1e-6 * max(rates), (max(errors), max(rates))


def test_native_and_python_plants_agree_with_friction_and_limits() -> None:
    from conftest import require_native

    require_native()
    robot = friction_arm().with_torque_limits({"joint1": 0.8})
    system = fj.ConstrainedRobot(
        robot,
        fj.Sphere("tool", (0, 0, 0), 0.3313305483867716),
        q_ref=np.array([-np.pi / 2, np.pi / 3]),
    )
    py, nat = fj.Plant(system, backend="python"), fj.Plant(system, backend="native")
    x = py.state(np.array([-np.pi / 2, np.pi / 3]))
    x[3 * 2 :] = [0.3, -0.2]
    u = np.array([2.0, -0.1])  # joint1 over its limit
    assert np.allclose(nat.derivative(x, u), py.derivative(x, u), rtol=1e-12, atol=1e-12)
    a, b = nat.advance(x, u, 0.01), py.advance(x, u, 0.01)
    assert np.allclose(a, b, rtol=1e-11, atol=1e-12)
    clipped = np.array([0.8, -0.1])
    assert np.array_equal(nat.advance(x, u, 0.01), nat.advance(x, clipped, 0.01))
    assert np.allclose(
        nat.advance(x, u, 0.01, method="dopri5"),
        py.advance(x, u, 0.01, method="dopri5"),
        rtol=1e-9,
        atol=1e-10,
    )
    mn, mp = nat.measure(0.0, x, u), py.measure(0.0, x, u)
    assert np.allclose(mn.lam, mp.lam, rtol=1e-10, atol=1e-10)
    assert np.allclose(mn.dlam, mp.dlam, rtol=1e-6, atol=1e-6)


# --------------------------------------------------------------- controller
def test_the_motion_stage_compensates_the_models_link_friction(backend: str) -> None:
    robot = friction_arm(coulomb=0.3, damping=0.1)
    sphere = fj.Sphere("tool", (0, 0, 0), 0.3313305483867716)
    q0 = np.array([-np.pi / 2, np.pi / 3])
    system = fj.ConstrainedRobot(robot, sphere, q_ref=q0)
    clean = fj.ConstrainedRobot(robot.with_urdf_friction(False), sphere, q_ref=q0)
    from flexjoint.controllers.trajectories import Polynomial

    def reference(s: fj.ConstrainedRobot) -> fj.ConstrainedReference:
        return fj.ConstrainedReference(s, Polynomial(q0[:1], q0[:1] + 0.2, 2.0), 1.0)

    from flexjoint.scenarios.constants import IRIS_GAINS

    ctrl = fj.two_stage(system, reference(system), IRIS_GAINS, backend=backend)
    base = fj.two_stage(clean, reference(clean), IRIS_GAINS, backend="python")
    assert ctrl.native == (backend == "native")
    v = system.L(q0) @ np.array([0.4])
    m = fj.plant.Measurement(0.0, q0, v, robot.gravity(q0), np.zeros(2), np.zeros(1), np.zeros(1))
    a, b = ctrl.step(m), base.step(m)
    expected = robot.link_friction(v)
    assert np.allclose(a.tau_sd - b.tau_sd, expected, rtol=1e-10, atol=1e-12)
    assert np.any(np.abs(expected) > 0.05)


def friction_closed_loop(
    backend: str, loop: str = "auto", rigid: tuple[str, ...] = ()
) -> fj.RunLog:
    """0.4 s of IRIS-like links with link and motor friction, joint 1 limited to 2 N m.

    The plant and the controller's model (its own copy) both carry the friction; the
    two-stage controller has the paper's IRIS gains; the joints in ``rigid`` have no spring.
    Also used by tests/test_native_loop.py.
    """
    from flexjoint.controllers.trajectories import Polynomial
    from flexjoint.scenarios.constants import IRIS_GAINS

    robot = friction_arm(coulomb=0.1, damping=0.05).with_torque_limits({"joint1": 2.0})
    if rigid:
        robot = robot.with_drives(robot.drives.with_rigid(rigid))
    sphere = fj.Sphere("tool", (0, 0, 0), 0.3313305483867716)
    q0 = np.array([-np.pi / 2, np.pi / 3])
    truth = fj.ConstrainedRobot(robot, sphere, q_ref=q0)
    model = fj.ConstrainedRobot(robot.with_drives(robot.drives), sphere, q_ref=q0)
    reference = fj.ConstrainedReference(model, Polynomial(q0[:1], q0[:1] + 0.5, 0.5), 2.0)
    ctrl = fj.two_stage(model, reference, IRIS_GAINS, backend=backend)
    plant = fj.Plant(truth, backend=backend)
    assert plant.backend == backend and ctrl.native == (backend == "native")
    return fj.simulate(plant, ctrl, plant.state(q0), 0.4, progress=False, loop=loop)


def test_a_closed_loop_with_friction_and_limits_is_the_same_on_both_backends() -> None:
    from conftest import require_native

    require_native()
    py, nat = (friction_closed_loop(backend) for backend in ("python", "native"))
    assert py.metadata["saturation"]["ticks"][0] > 10  # the limit binds
    assert nat.metadata["saturation"] == py.metadata["saturation"]
    for name in ("q", "dq", "qm", "dqm", "lam", "u", "u_applied"):
        assert np.allclose(nat.signals[name], py.signals[name], rtol=1e-8, atol=1e-9), name


def test_a_run_log_saves_drives_with_friction_in_its_metadata(tmp_path) -> None:
    """Scenarios record their drives (vars of a JointDrive, whose friction is a dataclass)."""
    from flexjoint.loop.runlog import SIGNALS, RunLog

    drive = fj.JointDrive(0.1, 0.2, 100.0, friction=FRICTION, torque_limit=5.0)
    signals = {name: np.zeros((2, 1)) for name in SIGNALS}
    signals["t"] = np.array([0.0, 1e-3])
    log = RunLog(signals, {}, {"drives": {"a": vars(drive)}})
    saved = RunLog.load(log.save(tmp_path / "d.npz")).metadata["drives"]["a"]
    assert saved["friction"] == FRICTION.to_dict() and saved["torque_limit"] == 5.0
    assert fj.model.Friction(**saved["friction"]) == FRICTION
