"""Controllers: gain check, bad input, A1 structure, and closed-loop behaviour on IRIS.

Every test that steps a controller runs on both backends (the ``backend`` fixture)
and checks that the plant and the controller ran on the backend asked for.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import SLOW_ON_PYTHON

import flexjoint as fj
from flexjoint.controllers.errors import GainError, TrajectoryError
from flexjoint.controllers.gains import MotionGains, TorqueGains, check_gains
from flexjoint.controllers.motion import ConstrainedMotionStage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.torque import JointTorqueStage
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.controllers.two_stage import TwoStageController
from flexjoint.exceptions import ControllerError
from flexjoint.plant.measurement import A1_FIELDS, Measurement
from flexjoint.scenarios import IRIS_GAINS, IRIS_Q0, build, iris_reference, iris_system


def _build(name: str, duration: float, backend: str, **options):
    """The scenario ``name`` on ``backend``, after checking that this is what will run."""
    b = build(name, duration, backend=backend, **options)
    assert b.plant.backend == backend
    assert b.controller.native == (backend == "native")
    return b


# ------------------------------------------------------------------ gains
def test_paper_gains_pass_lemma_1() -> None:
    g = IRIS_GAINS
    check = check_gains(
        MotionGains.make(2, 1, g["K_lD"], g["Lambda_l"], g["k_I"]),
        TorqueGains.make(2, g["K_tD"], g["Lambda_t"]),
    )
    assert check.ok and check.q_min_eig > 0
    # Lambda_t^2 K_tD - 1/(4 K_lD), computed by hand
    assert np.allclose(check.margins, [20**2 * 0.015 - 0.125, 25**2 * 0.012 - 0.125])


def test_gains_violating_lemma_1_are_refused() -> None:
    system = iris_system()
    ref = iris_reference(system)
    mg = MotionGains.make(2, 1, 0.01, 25.0, 10.0)  # 1/(4 K_lD) = 25 > Lambda_t^2 K_tD
    tg = TorqueGains.make(2, (0.015, 0.012), (20.0, 25.0))
    motion = ConstrainedMotionStage(system, ref, mg)
    torque = JointTorqueStage(system.robot, tg)
    with pytest.raises(GainError, match="Lemma 1 FAILS"):
        TwoStageController(motion, torque)
    c = TwoStageController(motion, torque, allow_unstable_gains=True)
    assert not c.gain_check.ok and c.gain_check.q_min_eig < 0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"K_lD": [1.0, 2.0, 3.0]}, "K_lD must be a scalar or have 2 entries"),
        ({"K_lD": -1.0}, "K_lD entries must be finite and > 0"),
        ({"Lambda_l": [1.0, 2.0]}, "Lambda_l must be a scalar or have 1 entries"),
        ({"k_I": -3.0}, "k_I entries must be finite and >= 0"),
    ],
)
def test_bad_motion_gains(kwargs: dict, match: str) -> None:
    args = {"K_lD": 2.0, "Lambda_l": 25.0, "k_I": 10.0, **kwargs}
    with pytest.raises(GainError, match=match):
        MotionGains.make(2, 1, **args)


def test_bad_torque_gains_and_mismatched_arm() -> None:
    with pytest.raises(GainError, match="K_tD"):
        TorqueGains.make(2, [0.1, 0.1, 0.1], 20.0)
    with pytest.raises(GainError, match="Lambda_t entries"):
        TorqueGains.make(2, 0.1, np.nan)
    system = iris_system()
    with pytest.raises(ControllerError, match="MotionGains.make"):
        ConstrainedMotionStage(system, iris_reference(system), MotionGains.make(3, 1, 1, 1, 1))


def test_trajectory_leaving_reachable_set() -> None:
    robot = fj.load_iris()
    system = fj.ConstrainedRobot(
        robot, fj.Plane("tool", (0.3, 0.0, 0.0), (1.0, 0.0, 0.0)), independent=["joint1"]
    )
    q = system.project(np.array([0.0, 0.5]))
    traj = Polynomial([q[0]], [np.pi / 2], 1.0)  # x = 0.3 m is out of reach at q1 = 90 deg
    with pytest.raises(TrajectoryError, match="leaves the constraint's reachable set"):
        ConstrainedReference(system, traj, 1.0, q_guess=q)


# --------------------------------------------------------------- structure
def test_measurement_is_a1_only() -> None:
    assert tuple(f.name for f in dataclasses.fields(Measurement)) == A1_FIELDS
    assert "qm" not in A1_FIELDS


def test_controller_sees_measurements_and_its_own_model(backend: str) -> None:
    b = _build("iris-adaptive-robust", 0.01, backend)
    c = b.controller
    assert isinstance(c, TwoStageController)
    assert c.motion.system is not b.plant.system
    assert c.motion.robot is not b.plant.robot
    assert c.torque.robot is not b.plant.robot
    # docs/scenario.md, parameter uncertainty: the model starts wrong
    assert not np.allclose(c.state.P_hat, b.plant.robot.inertial_parameters())
    assert not np.allclose(c.torque.robot.stiffness, b.plant.robot.stiffness)
    seen = []

    class Spy(fj.controllers.Controller):
        def step(self, measurement):
            seen.append(measurement)
            return c.step(measurement)

    spy = Spy()
    spy.period = c.period
    fj.simulate(b.plant, spy, b.x0, 0.005)
    assert seen and all(type(m) is Measurement for m in seen)


# ----------------------------------------------------------- closed loop
@SLOW_ON_PYTHON
def test_known_parameters_converge(backend: str, scenario_run) -> None:
    # Theorem 1: r_l, r_t, e_f -> 0 exponentially once q_d is constant (t > 2 s).
    # The slowest closed-loop rates here are about k_I = 10 /s and the torque loop
    # (B_ts + K_tD) / I_ts ~ 60 /s, so by t = 4.5 s the errors left at t = 2 s
    # (< 0.1 rad, < 1) have shrunk by e^-25: 1e-6 leaves room for the 1 ms sampling.
    _, log = scenario_run("iris-known", 5.0, backend)
    assert log.status == "completed"
    late = log.t > 4.5
    assert np.abs(log.q[late] - log.q_des[late]).max() < 1e-6
    assert np.abs(log.lam[late] - log.lam_des[late]).max() < 1e-4
    assert np.abs(log.tau_s[late] - log.tau_sd[late]).max() < 1e-4


@pytest.mark.slow  # 1 s of the arm on the Python backend
def test_model_derivatives_match_the_logged_torque(backend: str, scenario_run) -> None:
    # the compiled step has the model's derivatives; the native loop does not (yet)
    b, log = scenario_run("iris-known", 1.0, backend, derivatives="model")
    assert b.controller.native == (backend == "native")
    if backend == "native":
        assert log.metadata["loop"] == "python"
        assert "derivatives='model' runs in the compiled step" in log.metadata["loop_reason"]
    assert log.status == "completed"
    d1 = log.extras["tau_sd_dot"]
    fd = np.gradient(log.tau_sd, log.t, axis=0)
    inner = slice(50, -50)
    scale = np.abs(d1[inner]).max()
    assert np.abs(d1[inner] - fd[inner]).max() < 2e-2 * scale


@SLOW_ON_PYTHON
@pytest.mark.xdist_group("iris-runs")  # shares its runs (tests/conftest.py: scenario_run)
def test_adaptive_robust_beats_nonadaptive_with_the_same_wrong_model(
    backend: str, scenario_run
) -> None:
    _, adaptive = scenario_run("iris-adaptive-robust", 5.0, backend)
    _, fixed = scenario_run("iris-nonadaptive", 5.0, backend)
    assert adaptive.status == fixed.status == "completed"
    late = adaptive.t > 4.0
    e_ad = np.abs(adaptive.q[late] - adaptive.q_des[late]).max()
    e_fx = np.abs(fixed.q[late] - fixed.q_des[late]).max()
    # the non-adaptive controller keeps the gravity-model offset L^T (G_hat - G) / (K_lD Lambda_l)
    assert e_fx > 5e-3
    assert e_ad < 0.1 * e_fx
    assert not np.allclose(adaptive.extras["P_hat"][-1], adaptive.extras["P_hat"][0])


@SLOW_ON_PYTHON
def test_rigid_baselines(backend: str, scenario_run) -> None:
    _, link = scenario_run("iris-rigid-link", 5.0, backend)
    assert link.status == "diverged"
    assert 0.0 < link.metadata["diverged_at"] < 5.0
    _, rotor = scenario_run("iris-rigid-rotor", 5.0, backend)
    assert rotor.status == "completed"
    late = rotor.t > 3.0
    err = rotor.lam[late, 0] - rotor.lam_des[late, 0]
    assert np.abs(rotor.q).max() < 2 * np.pi  # bounded
    assert err.max() - err.min() > 1.0  # but it keeps oscillating
    assert np.count_nonzero(np.diff(np.sign(err - err.mean()))) >= 4


def test_controller_state_is_reset_between_runs(backend: str) -> None:
    b = _build("iris-known", 0.05, backend)
    a = fj.simulate(b.plant, b.controller, b.x0, b.duration)
    c = fj.simulate(b.plant, b.controller, b.x0, b.duration)
    assert np.array_equal(a.u, c.u)


def test_reference_starts_at_the_initial_configuration() -> None:
    system = iris_system()
    ref = iris_reference(system)
    q = ref.full_configuration(0.0)
    assert np.allclose(q, IRIS_Q0, atol=1e-10)


def test_python_fast_link_acceleration_matches_the_reduced_solve() -> None:
    """q'' by one KKT call (the Python stage's hot path) equals the solve of (15) term by term."""
    b = _build("iris-adaptive-robust", 0.01, "python")
    motion = b.controller.motion
    rng = np.random.default_rng(5)
    system = motion.system
    for _ in range(5):
        q = system.project(np.array([rng.uniform(-1.5, 0.5), 1.0]))
        dq = system.L(q) @ rng.normal(size=1)
        tau_s = rng.normal(size=2)
        P = b.controller.state.P_hat
        terms = motion.desired_torque(0.3, q, dq, np.zeros(1), P)
        fast = motion.link_acceleration(q, dq, tau_s, P, terms)
        slow = motion.link_acceleration(q, dq, tau_s, P)
        assert np.allclose(fast, slow, rtol=1e-10, atol=1e-10)


@SLOW_ON_PYTHON
def test_two_stage_on_a_free_arm_kappa_0(backend: str) -> None:
    """No constraint: the same controllers track a joint-space reference (F_c = 0)."""
    truth = fj.ConstrainedRobot(fj.load_iris(), [])
    model = fj.ConstrainedRobot(fj.load_iris(), [])
    plant = fj.Plant(truth, backend=backend)
    x0 = plant.state(np.array([-0.45, 0.55]))  # 0.05 rad off the reference's start
    ref = ConstrainedReference(model, Polynomial([-0.5, 0.5], [0.5, 1.0], 2.0), np.zeros(0))
    motion = ConstrainedMotionStage(model, ref, MotionGains.make(2, 0, 2.0, 25.0))
    torque = JointTorqueStage(model.robot, TorqueGains.make(2, (0.015, 0.012), (20, 25)))
    controller = TwoStageController(motion, torque, backend=backend)
    log = fj.simulate(plant, controller, x0, 4.0)
    assert log.metadata["plant_backend"] == log.metadata["controller_backend"] == backend
    assert np.abs(log.q[0] - log.q_des[0]).max() == pytest.approx(0.05)
    assert np.abs(log.q[log.t > 3.5] - log.q_des[log.t > 3.5]).max() < 1e-6
    assert log.lam.shape == (len(log), 0)


@SLOW_ON_PYTHON
@pytest.mark.parametrize(
    ("name", "tol"),
    [
        ("iris-known", 1e-10),
        ("iris-nonadaptive", 1e-10),
        # the robust law switches (sign of Y_t^T r_t) at the ticks: a step change can
        # move a switch by one tick, so the runs agree to a small part of the error
        ("iris-adaptive-robust", 1e-2),
    ],
)
def test_closed_loop_halving_the_step_changes_nothing_material(
    name: str, tol: float, backend: str
) -> None:
    """docs/scenario.md: RK4 at 1e-4 s vs 5e-5 s under the 1 kHz controller."""
    runs = []
    for step in (1e-4, 5e-5):
        b = _build(name, 1.0, backend)
        runs.append(fj.simulate(b.plant, b.controller, b.x0, b.duration, max_step=step))
    a, h = runs
    scale = 1.0 if tol < 1e-6 else np.abs(a.q - a.q_des).max()
    assert np.abs(a.q - h.q).max() < tol * scale
    assert np.abs(a.lam - h.lam).max() < max(tol, 1e-8) * max(1.0, np.abs(a.lam - a.lam_des).max())


@SLOW_ON_PYTHON
@pytest.mark.xdist_group("iris-runs")  # shares its runs (tests/conftest.py: scenario_run)
def test_adaptive_with_base_parameters_beats_nonadaptive(backend: str, scenario_run) -> None:
    b, adaptive = scenario_run("iris-adaptive-robust", 5.0, backend, base=True)
    assert b.controller.state.P_hat.size < 20
    _, fixed = scenario_run("iris-nonadaptive", 5.0, backend)  # the run is cached
    late = adaptive.t > 4.0
    e_ad = np.abs(adaptive.q[late] - adaptive.q_des[late]).max()
    e_fx = np.abs(fixed.q[late] - fixed.q_des[late]).max()
    assert e_ad < 0.1 * e_fx


def test_gains_are_validated_and_immutable_even_without_make() -> None:
    with pytest.raises(GainError, match="K_lD entries must be finite and > 0"):
        MotionGains(np.array([1.0, -1.0]), np.array([1.0]), np.array([0.0]))
    with pytest.raises(GainError, match="add up"):
        MotionGains(np.array([1.0, 1.0]), np.array([1.0, 1.0]), np.array([1.0]))
    with pytest.raises(GainError, match="one per joint"):
        TorqueGains(np.array([0.1, 0.1]), np.array([20.0]))
    g = MotionGains.make(2, 1, 2.0, 25.0, 10.0)
    with pytest.raises(ValueError, match="read-only"):
        g.K_lD[0] = 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.K_lD = np.ones(2)  # type: ignore[misc]
