"""Mixed rigid and flexible joints: the compiled kernels against the Python reference.

The plant kernel and the control kernel (docs/rigid_joints.md) are pinned to the
Python code on IRIS with a rigid elbow (on its circle) and on UR5 with a rigid
wrist (on a table): plant derivative and measurements to 1e-12, controller ticks
replayed on the same measurements with the norm of tests/native_recipe.py (the
differences of ``tau_sd`` amplify rounding by 1/T and 1/T^2, so ``u`` of the
flexible joints is compared with the Python torque stage fed the native
``tau_sd``, its differences and the Python ``q''`` estimate).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import IRIS_RADIUS, require_native

import flexjoint as fj
from flexjoint.controllers.recipe import Adaptation, Robust, rigid_baseline, two_stage
from flexjoint.scenarios.constants import IRIS_GAINS, IRIS_Q0
from flexjoint.scenarios.iris import iris_reference

TOL = 1e-12
TICKS = 80


def _iris_system() -> fj.ConstrainedRobot:
    robot = fj.load_iris()
    robot = robot.with_drives(robot.drives.with_rigid(["joint2"]))
    return fj.ConstrainedRobot(
        robot, fj.Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS), q_ref=IRIS_Q0
    )


def _build(spec: str, backend: str):  # type: ignore[no-untyped-def]
    model = _iris_system()
    ref = iris_reference(model)
    if spec == "rigid-link":
        return rigid_baseline(model, ref, IRIS_GAINS, backend=backend)
    adaptive = Adaptation(0.1) if spec.startswith("adaptive") else None
    robust = Robust() if spec.endswith("robust") else None
    return two_stage(model, ref, IRIS_GAINS, adaptive=adaptive, robust=robust, backend=backend)


@functools.cache
def _recorded() -> tuple[fj.plant.Measurement, ...]:
    """Measurements of a Python closed loop on the mixed IRIS arm (known model)."""
    plant = fj.Plant(_iris_system(), backend="python")
    c = _build("known", "python")
    x, u, out = plant.state(IRIS_Q0), np.zeros(2), []
    for k in range(TICKS):
        m = plant.measure(k * c.period, x, u)
        out.append(m)
        u = c.step(m).u
        x = plant.advance(x, u, c.period)
    return tuple(out)


def _rel(a: np.ndarray, b: np.ndarray, extra: float = 0.0) -> float:
    err = float(np.max(np.abs(a - b), initial=0.0))
    return 0.0 if err == 0.0 else err / (float(np.max(np.abs(b), initial=0.0)) + extra)


def test_plant_kernel_matches_python_on_a_mixed_arm(ur5) -> None:
    require_native()
    robot = ur5.with_drives(ur5.drives.with_rigid(["wrist_1_joint", "wrist_2_joint"]))
    system = fj.ConstrainedRobot(robot, fj.Plane("tool0", (0.0, 0.0, 0.3), (0.0, 0.0, 1.0)))
    nat, py = fj.Plant(system, backend="native"), fj.Plant(system, backend="python")
    assert nat.backend == "native" and py.backend == "python"
    rng = np.random.default_rng(3)
    q = system.project(np.array([0.3, -1.2, 1.4, -1.6, -1.4, 0.4]))
    for _ in range(5):
        x = nat.state(q, qm=q[robot.flexible_index] + rng.normal(0, 1e-3, 4))
        x[6:12] += rng.normal(0, 0.5, 6)  # velocities off the constraint: drift terms act
        u = rng.normal(0, 5.0, 6)
        assert _rel(nat.derivative(x, u), py.derivative(x, u)) < TOL
        a, b = nat.measure(0.1, x, u, rotor=True), py.measure(0.1, x, u, rotor=True)
        for name in ("tau_s", "dtau_s", "lam", "qm", "dqm"):
            assert _rel(getattr(a, name), getattr(b, name), 1e-9) < 1e-9, name
        assert _rel(nat.constraint_force(x, u), py.constraint_force(x, u)) < TOL
        ya, yb = nat.advance(x, u, 1e-3), py.advance(x, u, 1e-3)
        assert _rel(ya, yb) < 1e-11


@pytest.mark.parametrize("spec", ["known", "known+robust", "adaptive+robust", "rigid-link"])
def test_control_kernel_matches_python_on_a_mixed_arm(spec: str) -> None:
    require_native()
    nat, py = _build(spec, "native"), _build(spec, "python")
    assert nat.native and not py.native
    T, worst, taus, prev = nat.period, {}, [], None
    two = spec != "rigid-link"
    f, r = py.motion.robot.flexible_index, py.motion.robot.rigid_index
    for m in _recorded():
        if two:  # the Python q'' estimate of this tick (tau_sd on the rigid joint's link)
            terms = py.motion.desired_torque(m.t, m.q, m.dq, py.state.z, py.state.P_hat)
            tau = terms.tau_sd.copy()
            tau[f] = m.tau_s
            ddq = py.motion.link_acceleration(m.q, m.dq, tau, py.state.P_hat, terms)
        a, b = nat.step(m), py.step(m)
        taus.append(float(np.max(np.abs(b.tau_sd))))
        bar = max(taus[-3:])
        errors = {"tau_sd": _rel(a.tau_sd, b.tau_sd), "z": _rel(nat.state.z, py.state.z)}
        if py.state.P_hat is not None:
            errors["P_hat"] = _rel(nat.state.P_hat, py.state.P_hat)
        if two:
            d1, d2 = a.extras["tau_sd_dot"], a.extras["tau_sd_ddot"]
            errors["tau_sd_dot"] = _rel(d1, b.extras["tau_sd_dot"], 2 * bar / T)
            errors["tau_sd_ddot"] = _rel(d2, b.extras["tau_sd_ddot"], 4 * bar / T**2)
            u_f, _ = py.torque.control(m, a.tau_sd[f], d1[f], d2[f], ddq)
            errors["u flexible | native tau_sd"] = _rel(a.u[f], u_f)
            rigid_u = a.tau_sd[r] + py.motion.robot.rotor_damping[r] * m.dq[r]
            errors["u rigid"] = _rel(a.u[r], rigid_u)
            if prev is not None:
                errors["tau_sd_dot | native"] = _rel(d1, (a.tau_sd - prev) / T)
            prev = a.tau_sd
        else:
            errors["u"] = _rel(a.u, b.u)
        for k, v in errors.items():
            worst[k] = max(worst.get(k, 0.0), v)
    bad = {k: v for k, v in worst.items() if not v <= TOL}
    assert not bad, f"native differs from python: {bad} (all: {worst})"


@pytest.mark.slow  # closed loops on both backends, the Python one seconds long
def test_closed_loop_tracking_on_both_backends_agrees() -> None:
    require_native()
    logs = {}
    for backend in ("python", "native"):
        plant = fj.Plant(_iris_system(), backend=backend)
        c = _build("known", backend)
        assert plant.backend == backend and c.native == (backend == "native")
        logs[backend] = fj.simulate(plant, c, plant.state(IRIS_Q0), 2.5)
    py, nat = logs["python"], logs["native"]
    err = np.abs(py.q - py.q_des).max(axis=1)
    assert err[-1] < 1e-6 and abs(py.lam[-1, 0] - 10.0) < 1e-3  # tracks the motion and force
    assert np.abs(nat.q - py.q).max() < 1e-8
    assert np.abs(nat.u - py.u).max() < 1e-6 * np.abs(py.u).max()
    # the log keeps (N, n) columns: the rigid elbow's rotor is its link
    assert py.qm.shape == (len(py), 2)
    np.testing.assert_array_equal(py.qm[:, 1], py.q[:, 1])


def test_all_rigid_arm_on_both_backends_agrees() -> None:
    require_native()
    logs = {}
    for backend in ("python", "native"):
        robot = fj.load_iris()
        robot = robot.with_drives(robot.drives.with_rigid(robot.joint_names))
        sys_ = fj.ConstrainedRobot(
            robot, fj.Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS), q_ref=IRIS_Q0
        )
        plant = fj.Plant(sys_, backend=backend)
        model = fj.ConstrainedRobot(
            robot.with_drives(robot.drives), fj.Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS),
            q_ref=IRIS_Q0,
        )  # fmt: skip
        c = two_stage(model, iris_reference(model), IRIS_GAINS, backend=backend)
        assert c.native == (backend == "native") and plant.size == 4
        logs[backend] = fj.simulate(plant, c, plant.state(IRIS_Q0), 0.5)
    assert np.abs(logs["native"].q - logs["python"].q).max() < 1e-9
    assert np.abs(logs["native"].u - logs["python"].u).max() < 1e-6
