"""Hostile inputs to constraints, sigma, gains, references and trajectories.

Each case asserts the flexjoint exception type and that the message names the bad value.
"""

import math

import numpy as np
import pytest
from hostile_fixtures import Q_START, RADIUS, check

import flexjoint as fj
from flexjoint.controllers.gains import MotionGains, TorqueGains
from flexjoint.controllers.reference import ConstrainedReference


@pytest.fixture(scope="module")
def iris():
    return fj.load_iris()


@pytest.fixture(scope="module")
def system(iris):
    return fj.ConstrainedRobot(iris, fj.Sphere("tool", radius=RADIUS), independent=[0])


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
    ("user-fun", lambda: fj.system.UserConstraint("tool", fun=None), "None"),
    ("user-grad", lambda: fj.system.UserConstraint("tool", grad="x"), "'x'"),
    ("user-hess", lambda: fj.system.UserConstraint("tool", hess=5), "5"),
    ("user-dim-zero", lambda: fj.system.UserConstraint("tool", dimension=0), "0"),
    ("user-dim-float", lambda: fj.system.UserConstraint("tool", dimension=1.5), "1.5"),
    ("user-fd-zero", lambda: fj.system.UserConstraint("tool", fd_step=0.0), "0.0"),
    ("user-fd-text", lambda: fj.system.UserConstraint("tool", fd_step="small"), "'small'"),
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
            fj.model.UnknownNameError,
            ["'nope'"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("base_link", radius=1)),
            fj.ConstraintError,
            ["'base_link'", "never moves"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere(999, radius=1)),
            fj.model.UnknownNameError,
            ["999"],
        ),
        (lambda r: fj.ConstrainedRobot(r, "circle"), fj.ConstraintError, ["'circle'"]),
        (
            lambda r: fj.ConstrainedRobot(r, [fj.Sphere("tool", radius=1), fj.Plane("tool")]),
            fj.ConstraintError,
            ["2 constraint rows", "2 joints"],
        ),
        (
            lambda r: fj.ConstrainedRobot(r, fj.Sphere("tool", radius=RADIUS), independent=["x"]),
            fj.model.UnknownNameError,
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
            fj.system.SingularConstraintError,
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
        fj.model.AmbiguousNameError,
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
        fj.system.UnreachableConstraintError,
        ["|Psi|"],
    ),
]


@pytest.mark.parametrize(
    ("call", "part"),
    [
        (lambda s: s.kinematics(np.zeros(3)), "(3,)"),
        (lambda s: s.kinematics(np.zeros(2), np.zeros(4)), "(4,)"),
        (lambda s: s.points(np.zeros(5)), "(5,)"),
        (lambda s: s.L(np.zeros(1)), "(1,)"),
        (lambda s: s.check_on_constraint(np.zeros(3)), "(3,)"),
        (lambda s: s.reduced_terms(np.zeros(2), np.zeros(3)), "(3,)"),
        (lambda s: s.reduced_kinematics(np.zeros(4), np.zeros(2)), "(4,)"),
    ],
    ids=["psi", "jdot", "points", "L", "check", "reduced-terms", "reduced-kinematics"],
)
def test_bad_kinematics_arrays(system, call, part):
    check(lambda: call(system), fj.RobotModelError, part, "(2,)")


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
    check(make, fj.controllers.GainError, *parts)


def _reference(system, **kwargs):
    args = {
        "trajectory": fj.Polynomial([-np.pi / 2], [-np.pi / 2 + 0.1], 1.0),
        "lam_d": 1.0,
        "q_guess": Q_START,
        **kwargs,
    }
    return ConstrainedReference(system, **args)


REFERENCE_CASES = [
    (
        "lam-size",
        {"lam_d": [1.0, 2.0]},
        fj.controllers.TrajectoryError,
        ["[1.0, 2.0]", "1 numbers"],
    ),
    ("lam-text", {"lam_d": "strong"}, fj.controllers.TrajectoryError, ["'strong'"]),
    ("lam-nan", {"lam_d": math.nan}, fj.controllers.TrajectoryError, ["nan"]),
    (
        "lam-traj-dim",
        {"lam_d": fj.Polynomial([0, 0], [1, 1], 1.0)},
        fj.controllers.TrajectoryError,
        ["dimension 1"],
    ),
    (
        "traj-dim",
        {"trajectory": fj.Polynomial([0, 0], [1, 1], 1.0)},
        fj.controllers.TrajectoryError,
        ["dimension 2"],
    ),
    ("traj-type", {"trajectory": [0.0, 1.0]}, fj.controllers.TrajectoryError, ["[0.0, 1.0]"]),
    ("q-guess", {"q_guess": np.zeros(3)}, fj.RobotModelError, ["q_guess", "(3,)"]),
    ("lam-none", {"lam_d": None}, fj.controllers.TrajectoryError, ["None"]),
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
    ("spline-3d", lambda: fj.Spline(np.arange(8.0), np.zeros((8, 2, 2))), ["(8, 2, 2)"]),
]


@pytest.mark.parametrize(
    ("make", "parts"), [c[1:] for c in TRAJECTORY_CASES], ids=[c[0] for c in TRAJECTORY_CASES]
)
def test_bad_trajectories(make, parts):
    check(make, fj.controllers.TrajectoryError, *parts)


@pytest.mark.parametrize(
    ("u", "part"), [([math.nan, 0.0], "nan"), ([[1.0]], "array([[1.]])")], ids=["nan", "2d"]
)
def test_bad_constant_torque(u, part):
    check(lambda: fj.ConstantTorque(np.array(u), kappa=1), fj.ControllerError, part)
