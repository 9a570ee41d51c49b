"""Hostile inputs to constraints, sigma, gains, references, trajectories, the plant and simulate.

Each case asserts the flexjoint exception type and that the message names the bad value.
"""

import math

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.controllers.base import Controller, ControlOutput
from flexjoint.controllers.gains import MotionGains, TorqueGains
from flexjoint.controllers.reference import ConstrainedReference

RADIUS = 0.3313305483867716  # the IRIS circle (tests/conftest.py)
Q_START = np.array([-np.pi / 2, np.pi / 3])


@pytest.fixture(scope="module")
def iris():
    return fj.load_iris()


@pytest.fixture(scope="module")
def system(iris):
    return fj.ConstrainedRobot(iris, fj.Sphere("tool", radius=RADIUS), independent=[0])


@pytest.fixture(scope="module", params=["python", "native"])
def plant(request, system):
    if request.param == "native":
        import flexjoint.native as native

        if native.unsupported_reason(system) is not None or not _native_built():
            pytest.skip("native kernels not built")  # tests/conftest.py require_native covers CI
    return fj.Plant(system, backend=request.param)


def _native_built() -> bool:
    import flexjoint.native as native

    reason = getattr(native, "unavailable_reason", lambda: None)()
    return reason is None


def check(make, exc, *parts):
    """``make()`` raises ``exc`` whose message contains every one of ``parts``."""
    with pytest.raises(exc) as info:
        make()
    msg = str(info.value)
    for part in parts:
        assert part in msg, (part, msg)
    return info.value


# ------------------------------------------------------------------ constraints
CONSTRAINT_CASES = [
    ("radius-text", lambda: fj.Sphere("tool", radius="0.3"), "'0.3'"),
    ("radius-neg", lambda: fj.Sphere("tool", radius=-1.0), "-1.0"),
    ("radius-zero", lambda: fj.Sphere("tool", radius=0), "0"),
    ("radius-nan", lambda: fj.Sphere("tool", radius=math.nan), "nan"),
    ("radius-none", lambda: fj.Sphere("tool", radius=None), "None"),
    ("radius-bool", lambda: fj.Sphere("tool", radius=True), "True"),
    ("center-text", lambda: fj.Sphere("tool", center="abc", radius=1), "'abc'"),
    ("center-2d", lambda: fj.Sphere("tool", center=(1, 2), radius=1), "(1, 2)"),
    ("center-nan", lambda: fj.Sphere("tool", center=(math.nan, 0, 0), radius=1), "nan"),
    ("center-words", lambda: fj.Sphere("tool", center=("a", 0, 0), radius=1), "'a'"),
    ("normal-zero", lambda: fj.Plane("tool", normal=(0, 0, 0)), "(0, 0, 0)"),
    ("normal-text", lambda: fj.Plane("tool", normal="up"), "'up'"),
    ("plane-point-2d", lambda: fj.Plane("tool", point=(0, 1)), "(0, 1)"),
    ("direction-zero", lambda: fj.Line("tool", direction=(0, 0, 0)), "(0, 0, 0)"),
    ("direction-inf", lambda: fj.Line("tool", direction=(math.inf, 0, 0)), "inf"),
    ("frame-empty", lambda: fj.Sphere("", radius=1), "''"),
    ("frame-none", lambda: fj.Sphere(None, radius=1), "None"),
    ("frame-float", lambda: fj.Sphere(3.5, radius=1), "3.5"),
    ("frame-bool", lambda: fj.Plane(True), "True"),
    ("frame-negative", lambda: fj.Line(-2), "-2"),
    ("user-fun", lambda: fj.UserConstraint("tool", fun=None), "None"),
    ("user-grad", lambda: fj.UserConstraint("tool", grad="x"), "'x'"),
    ("user-hess", lambda: fj.UserConstraint("tool", hess=5), "5"),
    ("user-dim-zero", lambda: fj.UserConstraint("tool", dimension=0), "0"),
    ("user-dim-float", lambda: fj.UserConstraint("tool", dimension=1.5), "1.5"),
    ("user-fd-zero", lambda: fj.UserConstraint("tool", fd_step=0.0), "0.0"),
    ("user-fd-text", lambda: fj.UserConstraint("tool", fd_step="small"), "'small'"),
]


@pytest.mark.parametrize(
    ("make", "part"), [c[1:] for c in CONSTRAINT_CASES], ids=[c[0] for c in CONSTRAINT_CASES]
)
def test_bad_constraint_values(make, part):
    check(make, fj.ConstraintError, part)


@pytest.mark.parametrize(
    ("make", "exc", "parts"),
    [
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("nope", radius=1)),
            fj.UnknownNameError,
            ["'nope'"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("base_link", radius=1)),
            fj.ConstraintError,
            ["'base_link'", "never moves"],
        ),
        (lambda r: fj.ConstrainedRobot(r, fj.Sphere(999, radius=1)), fj.UnknownNameError, ["999"]),
        (lambda r: fj.ConstrainedRobot(r, "circle"), fj.ConstraintError, ["'circle'"]),
        (
            lambda r: fj.ConstrainedRobot(r, [fj.Sphere("tool", radius=1), fj.Plane("tool")]),
            fj.ConstraintError,
            ["2 constraint rows", "2 joints"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("tool", radius=RADIUS), independent=["x"]),
            fj.UnknownNameError,
            ["'x'"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("tool", radius=RADIUS), independent=[5]),
            fj.ConstraintError,
            ["[5]"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("tool", radius=RADIUS), independent=[0, 1]),
            fj.ConstraintError,
            ["[0, 1]"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("tool", radius=RADIUS), backend="gpu"),
            fj.ConstraintError,
            ["'gpu'"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("tool", radius=RADIUS)),
            fj.SingularConstraintError,
            ["q_ref"],
        ),
    ],
    ids=[
        "unknown-frame",
        "base-frame",
        "frame-index",
        "not-constraint",
        "too-many",
        "indep-name",
        "indep-range",
        "indep-count",
        "backend",
        "singular-neutral",
    ],
)
def test_bad_constrained_robot(iris, make, exc, parts):
    check(lambda: make(iris), exc, *parts)


def test_duplicate_frame_name_lists_the_choices():
    z1 = fj.load_example_robot("z1")
    err = check(
        lambda: fj.ConstrainedRobot(z1, fj.Plane("gripperStator")),
        fj.AmbiguousNameError,
        "'gripperStator'",
        "index 16",
        "index 17",
        "'gripperStator:BODY'",
    )
    assert isinstance(err, fj.RobotModelError)
    by_index = fj.ConstrainedRobot(z1, fj.Plane(17))
    by_type = fj.ConstrainedRobot(z1, fj.Plane("gripperStator:BODY"))
    assert by_index.frame_ids == by_type.frame_ids == (17,)


SIGMA_CASES = [
    ("nan", lambda s: s.sigma(np.array([math.nan])), fj.ConstraintError, ["nan", "finite"]),
    ("inf", lambda s: s.sigma(np.array([math.inf])), fj.ConstraintError, ["inf"]),
    ("shape", lambda s: s.sigma(np.zeros(2)), fj.ConstraintError, ["(1,)", "(2,)"]),
    ("guess", lambda s: s.sigma(np.zeros(1), guess=[1, 2]), fj.ConstraintError, ["[1, 2]"]),
    ("path-2col", lambda s: s.sigma_path(np.zeros((3, 2)), [1.0]), fj.ConstraintError, ["(3, 2)"]),
    (
        "path-nan",
        lambda s: s.sigma_path(np.array([[0.0], [math.nan]]), [1.0]),
        fj.ConstraintError,
        ["[1]"],
    ),
    (
        "path-3d",
        lambda s: s.sigma_path(np.zeros((2, 1, 1)), [1.0]),
        fj.ConstraintError,
        ["(2, 1, 1)"],
    ),
    ("project", lambda s: s.project(np.zeros(3)), fj.RobotModelError, ["(3,)"]),
    ("project-nan", lambda s: s.project(np.array([0, math.nan])), fj.RobotModelError, ["nan"]),
    (
        "unreachable",
        lambda s: s.sigma(np.array([0.0]), guess=[1.0], max_iter=1),
        fj.UnreachableConstraintError,
        ["|Psi|"],
    ),
]


@pytest.mark.parametrize(
    ("call", "exc", "parts"), [c[1:] for c in SIGMA_CASES], ids=[c[0] for c in SIGMA_CASES]
)
def test_bad_sigma_arguments(system, call, exc, parts):
    check(lambda: call(system), exc, *parts)


# ------------------------------------------------------------- gains, references
GAIN_CASES = [
    ("K_lD-neg", lambda: MotionGains.make(2, 1, K_lD=-1.0, Lambda_l=1.0), ["K_lD", "-1.0"]),
    ("K_lD-nan", lambda: MotionGains.make(2, 1, K_lD=math.nan, Lambda_l=1.0), ["K_lD", "nan"]),
    ("K_lD-text", lambda: MotionGains.make(2, 1, K_lD="big", Lambda_l=1.0), ["K_lD", "'big'"]),
    ("K_lD-size", lambda: MotionGains.make(2, 1, K_lD=[1, 2, 3], Lambda_l=1.0), ["K_lD", "(3,)"]),
    ("Lambda-zero", lambda: MotionGains.make(2, 1, K_lD=1.0, Lambda_l=0.0), ["Lambda_l", "0.0"]),
    ("k_I-neg", lambda: MotionGains.make(2, 1, K_lD=1, Lambda_l=1, k_I=-2.0), ["k_I", "-2.0"]),
    ("K_tD-neg", lambda: TorqueGains.make(2, K_tD=-3.0, Lambda_t=1.0), ["K_tD", "-3.0"]),
    ("Lambda_t-inf", lambda: TorqueGains.make(2, K_tD=1.0, Lambda_t=math.inf), ["Lambda_t", "inf"]),
    (
        "K_tD-offdiag",
        lambda: TorqueGains.make(2, K_tD=[[1, 1], [0, 1]], Lambda_t=1.0),
        ["K_tD", "diagonal"],
    ),
]


@pytest.mark.parametrize(
    ("make", "parts"), [c[1:] for c in GAIN_CASES], ids=[c[0] for c in GAIN_CASES]
)
def test_bad_gains(make, parts):
    check(make, fj.GainError, *parts)


def _reference(system, **kwargs):
    args = {
        "trajectory": fj.Polynomial([-np.pi / 2], [-np.pi / 2 + 0.1], 1.0),
        "lam_d": 1.0,
        "q_guess": Q_START,
        **kwargs,
    }
    return ConstrainedReference(system, **args)


REFERENCE_CASES = [
    ("lam-size", {"lam_d": [1.0, 2.0]}, fj.TrajectoryError, ["[1.0, 2.0]", "1 numbers"]),
    ("lam-text", {"lam_d": "strong"}, fj.TrajectoryError, ["'strong'"]),
    ("lam-nan", {"lam_d": math.nan}, fj.TrajectoryError, ["nan"]),
    (
        "lam-traj-dim",
        {"lam_d": fj.Polynomial([0, 0], [1, 1], 1.0)},
        fj.TrajectoryError,
        ["dimension 1"],
    ),
    (
        "traj-dim",
        {"trajectory": fj.Polynomial([0, 0], [1, 1], 1.0)},
        fj.TrajectoryError,
        ["dimension 2"],
    ),
    ("traj-type", {"trajectory": [0.0, 1.0]}, fj.TrajectoryError, ["[0.0, 1.0]"]),
    ("q-guess", {"q_guess": np.zeros(3)}, fj.RobotModelError, ["q_guess", "(3,)"]),
    ("lam-none", {"lam_d": None}, fj.TrajectoryError, ["None"]),
]


@pytest.mark.parametrize(
    ("kwargs", "exc", "parts"),
    [c[1:] for c in REFERENCE_CASES],
    ids=[c[0] for c in REFERENCE_CASES],
)
def test_bad_reference(system, kwargs, exc, parts):
    check(lambda: _reference(system, **kwargs), exc, *parts)


TRAJECTORY_CASES = [
    ("start-text", lambda: fj.Polynomial("a", [1.0], 1.0), ["start", "'a'"]),
    ("goal-words", lambda: fj.Polynomial([0.0], ["far"], 1.0), ["goal", "['far']"]),
    ("duration-text", lambda: fj.Polynomial([0.0], [1.0], "long"), ["'long'"]),
    ("duration-neg", lambda: fj.Polynomial([0.0], [1.0], -1.0), ["-1.0"]),
    ("order", lambda: fj.Polynomial([0.0], [1.0], 1.0, order=7), ["7"]),
    ("shapes", lambda: fj.Polynomial([0.0], [1.0, 2.0], 1.0), ["(1,)", "(2,)"]),
    ("nan-start", lambda: fj.Polynomial([math.nan], [1.0], 1.0), ["finite"]),
    ("eval-nan", lambda: fj.Polynomial([0.0], [1.0], 1.0).evaluate(math.nan), ["nan"]),
    ("spline-few", lambda: fj.Spline(np.arange(3.0), np.zeros(3)), ["(3,)"]),
    ("spline-order", lambda: fj.Spline(-np.arange(8.0), np.zeros(8)), ["increase"]),
    ("spline-nan", lambda: fj.Spline(np.arange(8.0), np.full(8, math.nan)), ["finite"]),
    ("spline-text", lambda: fj.Spline("abc", np.zeros(8)), ["times", "'abc'"]),
]


@pytest.mark.parametrize(
    ("make", "parts"), [c[1:] for c in TRAJECTORY_CASES], ids=[c[0] for c in TRAJECTORY_CASES]
)
def test_bad_trajectories(make, parts):
    check(make, fj.TrajectoryError, *parts)


@pytest.mark.parametrize(
    ("u", "part"), [([math.nan, 0.0], "nan"), ([[1.0]], "array([[1.]])")], ids=["nan", "2d"]
)
def test_bad_constant_torque(u, part):
    check(lambda: fj.ConstantTorque(np.array(u), kappa=1), fj.ControllerError, part)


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
        fj.OffConstraintError,
        ["|Psi| = ", "tolerance 1e-06"],
    ),
    (
        "v0-off",
        {"x0": np.r_[Q_START, 1.0, 1.0, Q_START, 0, 0]},
        fj.OffConstraintError,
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

    user = fj.UserConstraint("tool", fun=fun, grad=lambda X: [2 * (X - c)])
    plant = fj.Plant(fj.ConstrainedRobot(iris, user, independent=[0]), backend="python")
    ctrl = fj.ConstantTorque(np.array([2.0, 0.0]), kappa=1)
    with pytest.raises(fj.FlexJointError) as info:
        fj.simulate(plant, ctrl, plant.state(Q_START), 0.5)
    assert info.value.log is not None and 0 < len(info.value.log) < 501
    assert info.value.log.status in ("failed", "diverged")
