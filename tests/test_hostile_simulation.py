"""Hostile inputs to the plant and to simulate, and runs that stop early (their logs are kept).

Each case asserts the flexjoint exception type and that the message names the bad value.
"""

import math

import numpy as np
import pytest
from hostile_fixtures import Q_START, RADIUS, check

import flexjoint as fj
from flexjoint.controllers.base import Controller, ControlOutput


@pytest.fixture(scope="module")
def iris():
    return fj.load_iris()


@pytest.fixture(scope="module")
def system(iris):
    return fj.ConstrainedRobot(iris, fj.Sphere("tool", radius=RADIUS), independent=[0])


@pytest.fixture(scope="module")
def plant(backend, system):
    """The IRIS plant on each backend (conftest's ``backend``: native fails under CI=true)."""
    made = fj.Plant(system, backend=backend)
    assert made.backend == backend
    return made


# -------------------------------------------------------------------- the plant
PLANT_CASES = [
    ("advance-neg", lambda p, x, u: p.advance(x, u, -1e-3), ["-0.001", "backwards"]),
    ("advance-nan", lambda p, x, u: p.advance(x, u, math.nan), ["nan"]),
    ("advance-inf", lambda p, x, u: p.advance(x, u, math.inf), ["inf"]),
    ("advance-text", lambda p, x, u: p.advance(x, u, "1ms"), ["'1ms'"]),
    ("max-step-zero", lambda p, x, u: p.advance(x, u, 1e-3, max_step=0.0), ["max_step", "0.0"]),
    ("max-step-neg", lambda p, x, u: p.advance(x, u, 1e-3, max_step=-1.0), ["max_step", "-1.0"]),
    ("advance-x", lambda p, x, u: p.advance(x[None], u, 1e-3), ["(1, 8)"]),
    ("advance-u", lambda p, x, u: p.advance(x, np.zeros(3), 1e-3), ["(3,)"]),
    ("advance-zero-bad-x", lambda p, x, u: p.advance(x[:5], u, 0.0), ["(5,)"]),
    ("derivative-2d", lambda p, x, u: p.derivative(x[None], u), ["(1, 8)"]),
    ("derivative-u", lambda p, x, u: p.derivative(x, np.zeros(1)), ["(1,)"]),
    ("derivative-list", lambda p, x, u: p.derivative([1.0, 2.0], u), ["(2,)"]),
    ("psi", lambda p, x, u: p.psi(np.zeros(3)), ["(3,)"]),
    ("force", lambda p, x, u: p.constraint_force(np.zeros(5)), ["(5,)"]),
    ("measure", lambda p, x, u: p.measure(0.0, x[:4], u), ["(4,)"]),
    ("state-off", lambda p, x, u: p.state(np.zeros(2)), ["|Psi|"]),
    ("state-shape", lambda p, x, u: p.state(np.zeros(3)), ["(3,)"]),
]


@pytest.mark.parametrize(
    ("call", "parts"), [c[1:] for c in PLANT_CASES], ids=[c[0] for c in PLANT_CASES]
)
def test_bad_plant_calls(plant, call, parts):
    x = plant.state(Q_START)
    check(lambda: call(plant, x, np.zeros(2)), fj.FlexJointError, *parts)


def test_advance_by_zero_is_a_copy(plant):
    x = plant.state(Q_START)
    y = plant.advance(x, np.zeros(2), 0.0)
    np.testing.assert_array_equal(y, x)
    assert y is not x


@pytest.mark.parametrize(
    ("call", "part"),
    [
        (lambda r: r.mass_matrix(np.zeros(3)), "[(3,)]"),
        (lambda r: r.coriolis_matrix(np.zeros(2), np.zeros(5)), "(5,)"),
        (lambda r: r.gravity(np.zeros(0)), "(0,)"),
        (lambda r: r.nonlinear_effects(np.zeros(1), np.zeros(2)), "(1,)"),
        (lambda r: r.potential_energy(np.zeros(4)), "(4,)"),
        (lambda r: r.kinetic_energy(np.zeros(2), np.zeros(3)), "(3,)"),
        (lambda r: r.scaled([1.0, 2.0, 3.0]), "[1.0, 2.0, 3.0]"),
        (lambda r: r.with_inertial_parameters(np.zeros(3)), "(3,)"),
    ],
    ids=["D", "C", "G", "nle", "potential", "kinetic", "scaled", "parameters"],
)
def test_bad_robot_arrays(iris, call, part):
    check(lambda: call(iris), fj.RobotModelError, part)


def test_plant_needs_a_constrained_robot(iris):
    check(lambda: fj.Plant(iris), fj.SimulationError, "ConstrainedRobot", "FlexibleJointRobot")


@pytest.mark.parametrize(
    ("args", "part"),
    [((-1.0,), "-1.0"), ((1.0, 0.0), "0.0"), (("soon",), "'soon'")],
    ids=["negative", "max-step", "text"],
)
def test_bad_integrate_interval(args, part):
    from flexjoint.plant.integrators import integrate_interval

    duration, *rest = args
    kwargs = {"max_step": rest[0]} if rest else {}
    check(
        lambda: integrate_interval(lambda y: -y, np.ones(1), duration, **kwargs),
        fj.SimulationError,
        part,
    )


def test_bad_stabilization(system):
    check(lambda: fj.Plant(system, stabilization=-1.0), fj.SimulationError, "-1.0")


# --------------------------------------------------------------------- simulate
def _sim(plant, **kwargs):
    args = {
        "controller": fj.ConstantTorque(np.zeros(2), kappa=1),
        "x0": plant.state(Q_START),
        "duration": 0.01,
        **kwargs,
    }
    return fj.simulate(plant, **args)


SIM_CASES = [
    ("duration-zero", {"duration": 0.0}, fj.SimulationError, ["0.0"]),
    ("duration-neg", {"duration": -1.0}, fj.SimulationError, ["-1.0"]),
    ("duration-nan", {"duration": math.nan}, fj.SimulationError, ["nan"]),
    ("duration-text", {"duration": "1s"}, fj.SimulationError, ["'1s'"]),
    ("duration-short", {"duration": 4e-4}, fj.SimulationError, ["0.0004", "one control period"]),
    ("max-step-nan", {"max_step": math.nan}, fj.SimulationError, ["max_step", "nan"]),
    ("max-step-text", {"max_step": "fine"}, fj.SimulationError, ["'fine'"]),
    ("integrator", {"integrator": "euler"}, fj.SimulationError, ["'euler'"]),
    ("bound-name", {"bounds": {"speed": 1.0}}, fj.SimulationError, ["'speed'"]),
    ("bound-neg", {"bounds": {"dq": -1.0}}, fj.SimulationError, ["'dq'", "-1.0"]),
    ("start-tol", {"start_tolerance": -1.0}, fj.SimulationError, ["start_tolerance", "-1.0"]),
    ("bounds-text", {"bounds": "tight"}, fj.SimulationError, ["'tight'"]),
    ("bound-text", {"bounds": {"dq": "big"}}, fj.SimulationError, ["'dq'", "'big'"]),
    ("metadata-text", {"metadata": "run 1"}, fj.SimulationError, ["'run 1'"]),
    ("on-tick", {"on_tick": 5}, fj.SimulationError, ["on_tick", "5"]),
    ("x0-shape", {"x0": np.zeros(5)}, fj.SimulationError, ["(5,)"]),
    ("x0-text", {"x0": "rest"}, fj.SimulationError, ["'rest'"]),
    (
        "x0-nan",
        {"x0": np.r_[Q_START, np.nan, 0.0, Q_START, 0.0, 0.0]},
        fj.SimulationError,
        ["finite", "[2]"],
    ),
    (
        "x0-off",
        {"x0": np.r_[Q_START + [0.0, 0.05], 0, 0, Q_START, 0, 0]},
        fj.system.OffConstraintError,
        ["|Psi| = ", "tolerance 1e-06"],
    ),
    (
        "v0-off",
        {"x0": np.r_[Q_START, 1.0, 1.0, Q_START, 0, 0]},
        fj.system.OffConstraintError,
        ["|J_c q0'| = ", "tolerance"],
    ),
    (
        "no-kappa",
        {"controller": fj.ConstantTorque(np.zeros(2))},
        fj.SimulationError,
        ["lam_des", "(0,)", "kappa=1"],
    ),
    (
        "u-size",
        {"controller": fj.ConstantTorque(np.zeros(3), kappa=1)},
        fj.ControllerError,
        ["3 torques"],
    ),
]


@pytest.mark.parametrize(
    ("kwargs", "exc", "parts"), [c[1:] for c in SIM_CASES], ids=[c[0] for c in SIM_CASES]
)
def test_bad_simulate_arguments(plant, kwargs, exc, parts):
    check(lambda: _sim(plant, **kwargs), exc, *parts)


@pytest.mark.parametrize(
    ("args", "part"),
    [
        (("a plant", fj.ConstantTorque(np.zeros(2), kappa=1)), "'a plant'"),
        ((None, None), "None"),
        ((None, "fast"), "'fast'"),
    ],
    ids=["plant", "controller-none", "controller-text"],
)
def test_simulate_needs_a_plant_and_a_controller(plant, args, part):
    the_plant = plant if args[0] is None else args[0]
    check(lambda: fj.simulate(the_plant, args[1], np.zeros(8), 0.01), fj.SimulationError, part)


def test_off_constraint_start_can_be_projected(plant):
    x0 = np.r_[Q_START + [0.0, 0.01], 0.0, 0.0, Q_START, 0.0, 0.0]
    log = _sim(plant, x0=x0, project_start=True)
    assert abs(log.psi[0, 0]) < 1e-10
    assert log.metadata["start_projected"]["psi_before"] > 1e-4
    np.testing.assert_allclose(log.q[0, 0], Q_START[0])  # independent joint kept


def test_duration_rounded_to_whole_periods_is_recorded(plant):
    log = _sim(plant, duration=0.0025)  # 2.5 periods of 1 ms
    assert len(log) == 3 and log.t[-1] == pytest.approx(0.002)
    assert log.metadata["duration"] == pytest.approx(0.002)
    assert log.metadata["duration_requested"] == 0.0025


class _Failing(Controller):
    """Fails (with ``error``) at tick ``at``."""

    period = 1e-3

    def __init__(self, error, at=5):
        self.error, self.at, self.ticks = error, at, 0

    def reset(self):
        self.ticks = 0

    def step(self, measurement):
        self.ticks += 1
        if self.ticks > self.at:
            raise self.error
        return ControlOutput(np.zeros(2), np.zeros(2), measurement.q, np.zeros(1))


@pytest.mark.parametrize(
    ("error", "exc", "status"),
    [
        (KeyboardInterrupt, fj.SimulationInterrupted, "interrupted"),
        (lambda: ValueError("bad value 42"), fj.SimulationError, "failed"),
        (lambda: fj.ControllerError("gains gone"), fj.ControllerError, "failed"),
        (lambda: np.linalg.LinAlgError("singular 7"), fj.SimulationError, "failed"),
    ],
    ids=["ctrl-c", "foreign", "flexjoint", "linalg"],
)
def test_every_stop_keeps_its_log(plant, error, exc, status):
    error = error()
    with pytest.raises(exc) as info:
        _sim(plant, controller=_Failing(error), duration=0.05)
    err = info.value
    log = err.log
    assert log.status == status and len(log) == 5
    assert err.time == pytest.approx(0.005) and log.metadata["stopped_at"] == pytest.approx(0.005)
    assert str(error).split(" (simulation stopped")[0] in log.metadata["message"]
    assert "t = 0.0050 s" in str(err) or status == "interrupted"
    assert np.all(np.isfinite(log.q))


class _WrongShape(_Failing):
    """Returns a torque of the wrong size from tick ``at`` on."""

    def step(self, measurement):
        self.ticks += 1
        u = np.zeros(3 if self.ticks > self.at else 2)
        return ControlOutput(u, np.zeros(2), measurement.q, np.zeros(1))


def test_wrong_shaped_torque_mid_run_keeps_the_log(plant):
    with pytest.raises(fj.SimulationError, match=r"u of shape \(3,\)") as info:
        _sim(plant, controller=_WrongShape(None, at=7), duration=0.05)
    assert info.value.log.status == "failed" and len(info.value.log) == 7
    assert info.value.time == pytest.approx(0.007)


class _NoDesired(Controller):
    """Leaves q_des to ``desired_configurations``, which fails."""

    period = 1e-3

    def step(self, measurement):
        return ControlOutput(np.zeros(2), np.zeros(2), None, np.zeros(1))

    def desired_configurations(self, times):
        raise RuntimeError("reference lost")


def test_failing_q_des_batch_keeps_every_tick(plant):
    with pytest.raises(fj.SimulationError, match="reference lost") as info:
        _sim(plant, controller=_NoDesired(), duration=0.01)
    log = info.value.log
    assert log.status == "failed" and len(log) == 11 and np.all(np.isnan(log.q_des))
    assert "desired_configurations" in log.metadata["message"]


def test_error_in_on_tick_keeps_the_ticks_computed(plant):
    def on_tick(t, x, out):
        if t > 0.0035:
            raise RuntimeError("viewer closed")

    with pytest.raises(fj.SimulationError, match="viewer closed") as info:
        _sim(plant, on_tick=on_tick)
    assert len(info.value.log) == 5  # the tick at 4 ms is complete and kept


def test_user_constraint_turning_nan_mid_run(iris):
    c = np.zeros(3)
    calls = []

    def fun(X):  # turns NaN after a while (as a user function might)
        calls.append(1)
        return [(X - c) @ (X - c) - RADIUS**2 if len(calls) < 300 else math.nan]

    user = fj.system.UserConstraint("tool", fun=fun, grad=lambda X: [2 * (X - c)])
    plant = fj.Plant(fj.ConstrainedRobot(iris, user, independent=[0]), backend="python")
    ctrl = fj.ConstantTorque(np.array([2.0, 0.0]), kappa=1)
    with pytest.raises(fj.FlexJointError) as info:
        fj.simulate(plant, ctrl, plant.state(Q_START), 0.5)
    assert info.value.log is not None and 0 < len(info.value.log) < 501
    assert info.value.log.status in ("failed", "diverged")
