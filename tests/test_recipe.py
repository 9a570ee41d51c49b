"""The recipe (flexjoint.controllers.recipe): every variant equals the hand-built controller.

Hand-built here means the stages and the wrapper constructed directly, as the
classes' own tests do; both controllers replay the same recorded measurements
and must give bit-identical outputs and states. Bad options are refused with
errors that name the value.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.benchmarking.cases import Case, arm_case, iris_case
from flexjoint.benchmarking.timing import record
from flexjoint.controllers.base import Controller
from flexjoint.controllers.errors import GainError
from flexjoint.controllers.gains import Gains, MotionGains, TorqueGains
from flexjoint.controllers.motion import (
    AdaptiveMotionStage,
    ConstrainedMotionStage,
    RigidMotionStage,
)
from flexjoint.controllers.recipe import Adaptation, Robust, own_model, rigid_baseline, two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.rigid import RigidBaselineController
from flexjoint.controllers.torque import JointTorqueStage, RobustTorqueStage
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.controllers.two_stage import TwoStageController
from flexjoint.exceptions import ControllerError
from flexjoint.scenarios import build
from flexjoint.scenarios.constants import IRIS_GAINS

TICKS = 25
ROOT = Path(__file__).resolve().parents[1]


@functools.cache
def _case(name: str) -> Case:
    return iris_case() if name == "iris" else arm_case(name)


@functools.cache
def _measurements(name: str) -> tuple:
    return tuple(record(_case(name), TICKS))


def _hand_gains(c: Case) -> tuple[MotionGains, TorqueGains]:
    g = c.gains
    return (
        MotionGains.make(c.n, c.kappa, g["K_lD"], g["Lambda_l"], g["k_I"]),
        TorqueGains.make(c.n, g["K_tD"], g["Lambda_t"]),
    )


def _hand(c: Case, variant: str, backend: str) -> Controller:
    """The controller of ``variant`` built from its stages (what the recipe replaces)."""
    wrong = variant.startswith("adaptive")
    system = c.model(wrong=wrong)
    ref = c.reference(system)
    mg, tg = _hand_gains(c)
    if variant in ("baseline-link", "baseline-rotor"):
        feedback = variant.split("-")[1]
        return RigidBaselineController(RigidMotionStage(system, ref, mg), feedback, backend=backend)
    motion: ConstrainedMotionStage
    if variant == "adaptive":
        motion = AdaptiveMotionStage(system, ref, mg, c.adaptation_gain)
    elif variant == "adaptive-base":
        motion = AdaptiveMotionStage(system, ref, mg, c.adaptation_gain, base=True, q_ref=c.q0)
    elif variant == "rigid-model":
        motion = RigidMotionStage(system, ref, mg)
    else:
        motion = ConstrainedMotionStage(system, ref, mg)
    torque: JointTorqueStage
    if variant in ("robust", "adaptive", "adaptive-base"):
        torque = RobustTorqueStage(system.robot, tg, law="per-parameter")
    elif variant == "single":
        torque = RobustTorqueStage(system.robot, tg, law="single", rho=2.0, epsilon=0.1)
    else:
        torque = JointTorqueStage(system.robot, tg)
    derivatives = "model" if variant == "model-derivatives" else "difference"
    return TwoStageController(motion, torque, derivatives=derivatives, backend=backend)


def _recipe(c: Case, variant: str, backend: str) -> Controller:
    """The same controller by the recipe."""
    system = c.model(wrong=variant.startswith("adaptive"))
    if variant in ("baseline-link", "baseline-rotor"):
        feedback = variant.split("-")[1]
        return rigid_baseline(system, c.reference, c.gains, feedback=feedback, backend=backend)
    options: dict[str, Any] = {
        "known": {},
        "robust": {"robust": Robust()},
        "single": {"robust": Robust("single", rho=2.0, epsilon=0.1)},
        "rigid-model": {"rigid_model": True},
        "model-derivatives": {"derivatives": "model"},
        "adaptive": {"adaptive": Adaptation(c.adaptation_gain), "robust": Robust()},
        "adaptive-base": {
            "adaptive": Adaptation(c.adaptation_gain, base=True, q_ref=c.q0),
            "robust": Robust(),
        },
    }[variant]
    return two_stage(system, c.reference, c.gains, backend=backend, **options)


VARIANTS = (
    "known",
    "robust",
    "single",
    "rigid-model",
    "model-derivatives",
    "adaptive",
    "adaptive-base",
    "baseline-link",
    "baseline-rotor",
)


def _state(ctrl: Controller) -> list[np.ndarray]:
    state = ctrl.state  # type: ignore[attr-defined]
    out = [np.asarray(state.z)]
    if state.P_hat is not None:
        out.append(np.asarray(state.P_hat))
    return out


def _assert_same_run(a: Controller, b: Controller, meas: tuple) -> None:
    assert type(a) is type(b)
    assert type(a.motion) is type(b.motion)  # type: ignore[attr-defined]
    if isinstance(a, TwoStageController):
        assert isinstance(b, TwoStageController)
        assert type(a.torque) is type(b.torque) and a.derivatives == b.derivatives
    for k, m in enumerate(meas):
        x, y = a.step(m), b.step(m)
        assert np.array_equal(x.u, y.u), f"u differs at tick {k}"
        assert np.array_equal(x.tau_sd, y.tau_sd), f"tau_sd differs at tick {k}"
        assert np.array_equal(np.asarray(x.lam_des), np.asarray(y.lam_des))
        assert sorted(x.extras) == sorted(y.extras)
        for key in x.extras:
            assert np.array_equal(x.extras[key], y.extras[key]), f"{key} differs at tick {k}"
        for s, t in zip(_state(a), _state(b), strict=True):
            assert np.array_equal(s, t), f"state differs after tick {k}"


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_variant_equals_the_hand_built_controller(variant: str) -> None:
    c = _case("iris")
    meas = _measurements("iris")
    a, b = _recipe(c, variant, "python"), _hand(c, variant, "python")
    _assert_same_run(a, b, meas)
    # the outputs moved: the comparison is not between two zero signals
    a.reset()
    us = np.array([a.step(m).u for m in meas])
    assert np.ptp(us, axis=0).max() > 1e-6


@pytest.mark.parametrize("variant", ["known", "adaptive-base", "baseline-rotor"])
def test_on_an_arm_and_on_the_default_backend(variant: str) -> None:
    """Panda (n = 7, a plane): same controller, same backend choice ("auto")."""
    c = _case("panda")
    a, b = _recipe(c, variant, "auto"), _hand(c, variant, "auto")
    assert a.native == b.native  # type: ignore[attr-defined]
    _assert_same_run(a, b, _measurements("panda")[:10])


def test_the_recipe_passes_period_and_gain_options() -> None:
    c = _case("iris")
    system = c.model()
    ctrl = two_stage(system, c.reference, c.gains, period=2e-3, jet_step=1e-4, backend="python")
    assert ctrl.period == 2e-3 and ctrl.jet_step == 1e-4 and ctrl.gain_check.ok
    mine = ctrl.motion.system  # the controller's own copy of the system given
    assert mine is not system and mine.robot is not system.robot and ctrl.torque.robot is mine.robot
    assert ctrl.motion.reference.system is mine  # the reference function got the copy
    base = rigid_baseline(c.model(), c.reference, c.gains, period=5e-4, backend="python")
    assert base.period == 5e-4 and base.feedback == "link"
    robust = two_stage(c.model(), c.reference, c.gains, robust=Robust(rho=[0.1] * 9, epsilon=0.2))
    assert isinstance(robust.torque, RobustTorqueStage)
    assert np.array_equal(robust.torque.rho, np.full(9, 0.1))
    assert np.array_equal(robust.torque.epsilon, np.full(9, 0.2))
    mine = np.full(9, 0.1)
    option = Robust(rho=mine)
    assert mine.flags.writeable and not option.rho.flags.writeable  # a read-only copy


def test_gains_make_and_from_mapping() -> None:
    g = Gains.make(2, 1, K_lD=2.0, Lambda_l=25.0, k_I=10.0, K_tD=(0.015, 0.012), Lambda_t=20.0)
    assert g.n == 2 and g.kappa == 1
    assert np.array_equal(g.motion.K_lD, [2.0, 2.0]) and np.array_equal(g.motion.k_I, [10.0])
    assert np.array_equal(g.torque.K_tD, [0.015, 0.012])
    assert np.array_equal(g.torque.Lambda_t, [20.0, 20.0])
    m = Gains.from_mapping(IRIS_GAINS, 2, 1)
    assert np.array_equal(m.torque.Lambda_t, [20.0, 25.0])
    # the check by hand: Lambda_t^2 K_tD - 1 / (4 K_lD)
    assert np.allclose(m.check().margins, [20**2 * 0.015 - 0.125, 25**2 * 0.012 - 0.125])
    no_integral = Gains.from_mapping({k: v for k, v in IRIS_GAINS.items() if k != "k_I"}, 2, 1)
    assert np.array_equal(no_integral.motion.k_I, [0.0])


def _iris() -> tuple[fj.ConstrainedRobot, ConstrainedReference]:
    c = _case("iris")
    system = c.model()
    return system, c.reference(system)


@pytest.mark.parametrize(
    ("make", "error", "match"),
    [
        (lambda: Adaptation(-1.0), GainError, r"Gamma\^-1\) entries .* got \[-1.0\]"),
        (lambda: Adaptation([[0.1]]), ControllerError, r"got shape \(1, 1\)"),
        (lambda: Adaptation(0.1, base=True), ControllerError, "base=True.*needs q_ref"),
        (lambda: Adaptation(0.1, base=1), ControllerError, "base must be True or False, got 1"),
        (
            lambda: Adaptation(0.1, q_ref=[np.nan, 0.0]),
            ControllerError,
            r"q_ref must be a finite .* got \[nan, 0.0\]",
        ),
        (lambda: Adaptation("fast"), GainError, r"Gamma\^-1\) must be numbers, got 'fast'"),
        (
            lambda: Adaptation(0.1, q_ref="home"),
            ControllerError,
            "q_ref must be numbers, got 'home'",
        ),
        (lambda: Robust(rho={"a": 1}), GainError, r"Robust rho must be numbers, got \{'a': 1\}"),
        (lambda: Robust("nope"), ControllerError, "unknown robust law 'nope'.*per-parameter"),
        (lambda: Robust(epsilon=0.0), ControllerError, r"epsilon entries .* > 0, got \[0.0\]"),
        (lambda: Robust(rho=[1.0, -2.0]), ControllerError, r"rho entries .* got \[1.0, -2.0\]"),
        (lambda: Gains(TorqueGains.make(2, 1, 1), None), GainError, "must be a MotionGains"),
        (
            lambda: Gains(MotionGains.make(2, 1, 1, 1, 1), TorqueGains.make(3, 1, 1)),
            GainError,
            "K_lD has 2 entries but K_tD 3",
        ),
        (
            lambda: Gains.make(2, 1, K_lD=-1.0, Lambda_l=1, K_tD=1, Lambda_t=1),
            GainError,
            r"K_lD entries must be finite and > 0, got \[-1.0, -1.0\]",
        ),
        (lambda: Gains.from_mapping({"K_lD": 1}, 2, 1), GainError, r"\['Lambda_l', 'K_tD'"),
        (lambda: Gains.from_mapping({**IRIS_GAINS, "K_x": 1}, 2, 1), GainError, r"\['K_x'\]"),
        (lambda: Gains.from_mapping([1, 2], 2, 1), GainError, "got list"),
    ],
)
def test_bad_options_are_refused_by_name(make, error, match) -> None:
    with pytest.raises(error, match=match):
        make()


def test_bad_recipe_calls_are_refused_by_name() -> None:
    system, ref = _iris()
    with pytest.raises(ControllerError, match="rigid_model=True has no adaptive variant"):
        two_stage(system, ref, IRIS_GAINS, rigid_model=True, adaptive=Adaptation(0.1))
    with pytest.raises(ControllerError, match="unknown derivatives='fancy'"):
        two_stage(system, ref, IRIS_GAINS, derivatives="fancy")
    with pytest.raises(ControllerError, match="adaptive must be an Adaptation or None, got 0.1"):
        two_stage(system, ref, IRIS_GAINS, adaptive=0.1)  # type: ignore[arg-type]
    with pytest.raises(ControllerError, match="robust must be a Robust or None, got 'single'"):
        two_stage(system, ref, IRIS_GAINS, robust="single")  # type: ignore[arg-type]
    with pytest.raises(ControllerError, match="unknown feedback 'motor'"):
        rigid_baseline(system, ref, IRIS_GAINS, feedback="motor")
    with pytest.raises(ControllerError, match="ConstrainedRobot .*, got FlexibleJointRobot"):
        two_stage(system.robot, ref, IRIS_GAINS)  # type: ignore[arg-type]
    with pytest.raises(ControllerError, match="got int"):
        two_stage(system, lambda s: 3, IRIS_GAINS)  # type: ignore[arg-type,return-value]
    panda = _case("panda")
    with pytest.raises(GainError, match=r"n = 7 joints.*n = 2, kappa = 1.*Gains.make\(2, 1"):
        two_stage(system, ref, Gains.from_mapping(panda.gains, 7, 1))
    with pytest.raises(GainError, match=r"gains \['K_lD'\] missing"):
        rigid_baseline(system, ref, {"Lambda_l": 1.0})
    with pytest.raises(GainError, match="Lemma 1 FAILS"):
        two_stage(system, ref, {**IRIS_GAINS, "K_lD": 0.01})
    built = two_stage(system, ref, {**IRIS_GAINS, "K_lD": 0.01}, allow_unstable_gains=True)
    assert not built.gain_check.ok


def test_a_reference_for_another_partition_is_refused() -> None:
    c = _case("panda")
    system = c.model()
    mine = system.independent.tolist()
    swap = [j for j in range(7) if j != 1]  # joint 1 (the shoulder) made dependent
    other = fj.ConstrainedRobot(system.robot, system.constraints, independent=swap, q_ref=c.q0)
    q1 = c.q0[other.independent]
    ref = ConstrainedReference(other, Polynomial(q1, q1 + 0.01, 1.0), 10.0, q_guess=c.q0)
    with pytest.raises(ControllerError, match=rf"independent joints \{swap} of 7.*\{mine} of 7"):
        two_stage(system, ref, c.gains)


def test_own_model_is_a_separate_exact_copy() -> None:
    c = _case("panda")
    plant_system = c.plant.system
    model = own_model(plant_system)
    assert model.robot is not plant_system.robot
    assert model.robot.model is not plant_system.robot.model
    assert model.independent.tolist() == plant_system.independent.tolist()
    assert model.constraints == plant_system.constraints
    assert np.array_equal(
        model.robot.inertial_parameters(), plant_system.robot.inertial_parameters()
    )
    assert np.array_equal(model.robot.stiffness, plant_system.robot.stiffness)
    # the copy steps like the case's own fresh model
    a = two_stage(model, c.reference, c.gains, backend="python")
    b = two_stage(c.model(), c.reference, c.gains, backend="python")
    _assert_same_run(a, b, _measurements("panda")[:5])
    wrong = own_model(plant_system, plant_system.robot.scaled(1.3))
    assert wrong.robot.inertial_parameters()[0] == pytest.approx(
        1.3 * plant_system.robot.inertial_parameters()[0]
    )
    with pytest.raises(ControllerError, match="must not share the system's robot object"):
        own_model(plant_system, plant_system.robot)


@pytest.mark.parametrize("name", ["iris-known", "iris-adaptive-robust", "iris-rigid-rotor"])
def test_scenarios_give_the_controller_its_own_model(name: str) -> None:
    b = build(name, 0.01, backend="python")
    motion = b.controller.motion  # type: ignore[attr-defined]
    assert motion.system is not b.plant.system and motion.robot is not b.plant.robot
    assert motion.robot.model is not b.plant.robot.model
    if isinstance(b.controller, TwoStageController):
        assert b.controller.torque.robot is not b.plant.robot


def _constructions(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.id if isinstance(f, ast.Name) else getattr(f, "attr", "")
            if name in ("TwoStageController", "RigidBaselineController"):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    return found


#: Tests that test the wrapper classes themselves (and this file's hand-built twins).
CLASS_TESTS = {
    "test_controllers.py",
    "test_native_control_state.py",
    "test_estimation.py",  # the controller refuses an estimator of another model
    "test_recipe.py",
    "test_stages.py",
}


def test_only_the_recipe_builds_the_wrappers_from_stages() -> None:
    allowed = ROOT / "flexjoint" / "controllers" / "recipe.py"
    design = (
        ROOT / "flexjoint" / "controllers" / "tuning" / "design.py"
    )  # (17)+(20) to check its gains
    found = []
    for folder in ("flexjoint", "benchmarks", "tests"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            if path in (allowed, design) or path.name in CLASS_TESTS:
                continue
            found += _constructions(path)
    assert found == [], f"build controllers with flexjoint.controllers.recipe: {found}"
    assert _constructions(allowed), "the recipe itself constructs both wrappers"
