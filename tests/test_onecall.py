"""One call (issue 12 item 2): two_stage / rigid_baseline on the plant's system, table_under,
the tool-path error, and the README's quick start (run as written).

The controller built from the plant's own system works on its own copy: no
mutable object reachable from the controller is reachable from the plant
(walked attribute by attribute). Built that way it runs exactly like the
controller built by hand on a separate model.
"""

from __future__ import annotations

import re
import sys
import types
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.analysis.taskspace_metrics import relative_force_error
from flexjoint.controllers.recipe import rebind
from flexjoint.exceptions import RobotModelError
from flexjoint.model.errors import UnknownNameError

# IRIS on its circle and the Section 4 move (docs/iris.md, docs/scenario.md), stated here
RADIUS = 0.3313305483867716
Q0 = np.array([-np.pi / 2, np.pi / 3])
GAINS = {"K_lD": 2.0, "Lambda_l": 25.0, "k_I": 10.0, "K_tD": (0.015, 0.012), "Lambda_t": (20, 25)}

#: Immutable leaves: sharing them is sharing nothing.
ATOMS = (str, bytes, int, float, complex, bool, type(None), range, type, frozenset)


def iris_system() -> fj.ConstrainedRobot:
    return fj.ConstrainedRobot(fj.load_iris(), fj.Sphere("tool", radius=RADIUS), q_ref=Q0)


def iris_reference(system: fj.ConstrainedRobot) -> fj.ConstrainedReference:
    return fj.ConstrainedReference(system, fj.Polynomial([Q0[0]], [0.17], 2.0), 10.0, q_guess=Q0)


def _frozen(obj: Any) -> bool:
    """Values, not state: atoms, read-only arrays, frozen dataclasses (constraints, drives)."""
    if isinstance(obj, ATOMS):
        return True
    if isinstance(obj, np.ndarray):
        return not obj.flags.writeable
    params = getattr(type(obj), "__dataclass_params__", None)
    return bool(params is not None and params.frozen)


def _children(obj: Any) -> Iterator[Any]:
    if isinstance(obj, dict):
        yield from obj.keys()
        yield from obj.values()
    elif isinstance(obj, (list, tuple, set)):
        yield from obj
    elif isinstance(obj, types.MethodType):
        yield obj.__self__
    else:
        yield from getattr(obj, "__dict__", {}).values()
        for name in getattr(type(obj), "__slots__", ()):
            if hasattr(obj, name):
                yield getattr(obj, name)


def mutable_objects(root: Any) -> dict[int, Any]:
    """Every mutable object reachable from ``root`` through attributes and containers.

    Modules, classes and functions are not followed; tuples are followed but are
    not state themselves; frozen dataclasses are values (not followed).
    """
    seen: dict[int, Any] = {}
    found: dict[int, Any] = {}
    stack = [root]
    while stack:
        obj = stack.pop()
        if id(obj) in seen or _frozen(obj) or isinstance(obj, types.ModuleType):
            continue
        if isinstance(obj, (types.FunctionType, types.BuiltinFunctionType, type)):
            continue
        seen[id(obj)] = obj
        if not isinstance(obj, tuple):
            found[id(obj)] = obj
        stack.extend(_children(obj))
    return found


def test_the_walk_finds_what_is_shared() -> None:
    # the walk itself: a shared list and a shared pin.Model are found, frozen leaves are not
    shared, model = [1.0], pin.Model()
    a = {"x": shared, "m": model, "t": (np.zeros(2),)}
    b = type("B", (), {})()
    b.__dict__.update(y=[shared], m=model, f=fj.Plane("tool", (0, 0, 0), (0, 0, 1)))
    common = set(mutable_objects(a)) & set(mutable_objects(b))
    assert common == {id(shared), id(model)}


@pytest.mark.parametrize("kind", ["two-stage", "adaptive-robust", "rigid"])
def test_the_controller_shares_no_mutable_object_with_the_plant(kind: str) -> None:
    plant = fj.Plant(iris_system(), backend="python")
    reference = iris_reference(plant.system)  # built on the plant's own system
    if kind == "rigid":
        controller: fj.controllers.Controller = fj.controllers.rigid_baseline(
            plant.system, reference, GAINS
        )
    else:
        options = {"adaptive": fj.Adaptation(0.2), "robust": fj.Robust()}
        controller = fj.two_stage(
            plant.system, reference, GAINS, **(options if kind != "two-stage" else {})
        )
    fj.simulate(plant, controller, plant.state(Q0), 0.01)  # caches and buffers filled
    theirs = mutable_objects(plant)
    mine = mutable_objects(controller)
    assert id(plant.system.robot.model) in theirs and id(plant.system) in theirs
    motion = controller.motion  # type: ignore[attr-defined]
    assert id(motion.system.robot.model) in mine  # the walk reached the controller's model
    shared = [type(theirs[i]).__name__ for i in set(theirs) & set(mine)]
    assert shared == []
    assert id(motion.reference.system) in mine and reference.system is plant.system


@pytest.mark.parametrize("wrong", [False, True], ids=["known", "wrong-adaptive-robust"])
def test_one_call_on_the_plant_runs_like_a_controller_on_a_separate_model(
    backend: str, wrong: bool
) -> None:
    # the way scenarios built controllers before: a second system on a second robot
    def robot() -> fj.FlexibleJointRobot:
        r = fj.load_iris()
        return r.scaled((1.3, 0.7), inertia=1.3, damping=0.7, stiffness=1.3) if wrong else r

    options: dict[str, Any] = {"backend": backend}
    if wrong:
        options.update(adaptive=fj.Adaptation(0.2), robust=fj.Robust())
    plant = fj.Plant(iris_system(), backend=backend)
    x0 = plant.state(Q0)
    one = fj.two_stage(
        plant.system,
        iris_reference(plant.system),
        GAINS,
        model=robot() if wrong else None,
        **options,
    )
    separate = fj.ConstrainedRobot(robot(), fj.Sphere("tool", radius=RADIUS), q_ref=Q0)
    before = fj.two_stage(separate, iris_reference(separate), GAINS, **options)
    a = fj.simulate(plant, one, x0, 0.2)
    b = fj.simulate(fj.Plant(iris_system(), backend=backend), before, x0, 0.2)
    assert a.metadata["controller_backend"] == backend
    for name in ("q", "u", "tau_sd", "lam", "q_des"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_model_gives_the_controller_a_wrong_robot_of_its_own() -> None:
    system = iris_system()
    wrong = system.robot.scaled(1.3, stiffness=0.8)
    before = wrong.inertial_parameters().copy()
    c = fj.two_stage(system, iris_reference, GAINS, fj.Adaptation(0.2), fj.Robust(), model=wrong)
    robot = c.torque.robot  # the controller's model (the adaptive stage copies it once more)
    assert robot is not wrong and robot.model is not wrong.model and robot is not system.robot
    assert c.motion.system.robot is not wrong and c.motion.system.robot is not system.robot
    # the controller's model is the wrong one: links x1.3, springs x0.8 of the true values
    true = system.robot.inertial_parameters()
    np.testing.assert_allclose(robot.inertial_parameters(), 1.3 * true, rtol=1e-12)
    np.testing.assert_allclose(robot.stiffness, 0.8 * system.robot.stiffness, rtol=1e-12)
    plant = fj.Plant(system, backend="python")
    fj.simulate(plant, c, plant.state(Q0), 0.05)
    np.testing.assert_array_equal(wrong.inertial_parameters(), before)  # untouched by adaptation
    np.testing.assert_array_equal(system.robot.inertial_parameters(), true)


def test_a_reference_function_gets_the_controllers_copy() -> None:
    system = iris_system()
    got: list[fj.ConstrainedRobot] = []

    def reference(s: fj.ConstrainedRobot) -> fj.ConstrainedReference:
        got.append(s)
        return iris_reference(s)

    c = fj.controllers.rigid_baseline(system, reference, GAINS, feedback="rotor")
    assert got == [c.motion.system] and got[0] is not system
    assert c.motion.reference.system is got[0]


def test_rebind_keeps_the_reference_and_shares_no_array() -> None:
    system, other = iris_system(), iris_system()
    ref = iris_reference(system)
    copy = rebind(ref, other)
    assert copy is not ref and copy.system is other and ref.system is system
    assert rebind(copy, other) is copy
    for t in (0.0, 0.7, 2.5):
        np.testing.assert_array_equal(copy.motion(t), ref.motion(t))
        np.testing.assert_array_equal(copy.force(t), ref.force(t))
    np.testing.assert_array_equal(copy.full_configuration(1.0), ref.full_configuration(1.0))
    arrays = [v for v in vars(ref).values() if isinstance(v, np.ndarray)]
    assert arrays and not any(any(a is b for b in vars(copy).values()) for a in arrays)


def test_gains_auto_designs_for_the_controllers_model_and_reference() -> None:
    from flexjoint.controllers.tuning.design import design_gains

    system = iris_system()
    c = fj.two_stage(system, iris_reference, period=1e-3, backend="python")
    model = fj.controllers.own_model(system)
    expected = design_gains(model, 1e-3, reference=iris_reference(model))
    np.testing.assert_array_equal(c.motion.gains.K_lD, expected.motion.K_lD)
    np.testing.assert_array_equal(c.torque.gains.K_tD, expected.torque.K_tD)
    r = fj.controllers.rigid_baseline(system, iris_reference, backend="python")
    np.testing.assert_array_equal(r.motion.gains.Lambda_l, expected.motion.Lambda_l)


def test_gains_auto_without_the_design_module_names_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "flexjoint.controllers.tuning.design", None)  # import fails
    with pytest.raises(
        fj.controllers.GainError, match=r"flexjoint\.controllers\.tuning\.design.*Gains\.make"
    ):
        fj.two_stage(iris_system(), iris_reference, backend="python")


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (
            lambda s: fj.two_stage(s, iris_reference, GAINS, model=s),
            fj.ControllerError,
            "model must be the controller's robot .* got ConstrainedRobot",
        ),
        (
            lambda s: fj.two_stage(s, iris_reference, GAINS, model=fj.load_example_robot("ur5")),
            fj.ControllerError,
            r"model has joints \['shoulder_pan_joint'.*same arm",
        ),
        (
            lambda s: fj.two_stage(s, iris_reference, "manual"),
            fj.controllers.GainError,
            "gains must be Gains, a mapping of .* or 'auto', got 'manual'",
        ),
        (
            lambda s: fj.controllers.rigid_baseline(s, 0.17, GAINS),
            fj.ControllerError,
            "reference must be a ConstrainedReference or a function .* got float",
        ),
        (
            lambda s: fj.two_stage(s.robot, iris_reference, GAINS),
            fj.ControllerError,
            "system must be a ConstrainedRobot .* got FlexibleJointRobot",
        ),
    ],
)
def test_bad_one_calls_are_refused_by_name(call: Any, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        call(iris_system())


def test_table_under_the_tool_in_one_call(panda: fj.FlexibleJointRobot) -> None:
    q = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.6])
    table, point = fj.table_under(panda, "panda_hand_tcp", q)
    data = panda.model.createData()
    pin.framesForwardKinematics(panda.model, data, q)
    tcp = data.oMf[panda.model.getFrameId("panda_hand_tcp")].translation
    np.testing.assert_allclose(point, tcp, atol=1e-15)
    assert isinstance(table, fj.Plane) and table.frame == "panda_hand_tcp"
    np.testing.assert_allclose(table.normal, [0.0, 0.0, 1.0])
    system = fj.ConstrainedRobot(panda, table, q_ref=q)
    assert abs(system.kinematics(q).psi[0]) < 1e-15  # the tool is on the table at q
    tilted, _ = fj.table_under(panda, "panda_hand_tcp", q, normal=(0.0, 2.0, 0.0))
    np.testing.assert_allclose(tilted.normal, [0.0, 1.0, 0.0])


def test_table_under_refuses_bad_input_by_name(panda: fj.FlexibleJointRobot) -> None:
    q = np.zeros(7)
    with pytest.raises(UnknownNameError, match="'tcp'"):
        fj.table_under(panda, "tcp", q)
    with pytest.raises(RobotModelError, match=r"table is put under\) must have shape \(7,\)"):
        fj.table_under(panda, "panda_hand_tcp", np.zeros(6))
    with pytest.raises(RobotModelError, match="must be a FlexibleJointRobot.*got str"):
        fj.table_under("panda", "panda_hand_tcp", q)  # type: ignore[arg-type]
    with pytest.raises(fj.ConstraintError, match="normal must be non-zero"):
        fj.table_under(panda, "panda_hand_tcp", q, normal=(0.0, 0.0, 0.0))


# ------------------------------------------------------------ tool-path error
def _log(t: np.ndarray, q: np.ndarray, lam: np.ndarray, lam_d: np.ndarray) -> fj.RunLog:
    N, n = q.shape
    signals = {name: np.zeros((N, n)) for name in fj.loop.runlog.SIGNALS}
    signals.update(t=t, q=q, lam=lam, lam_des=lam_d, psi=np.zeros((N, lam.shape[1])))
    return fj.RunLog(signals)


class _Offset:
    """A "path": the tool point at the logged q (Pinocchio here) shifted by a known offset."""

    def __init__(self, robot: fj.FlexibleJointRobot, q: np.ndarray, t: np.ndarray) -> None:
        data = robot.model.createData()
        fid = robot.model.getFrameId("panda_hand_tcp")
        self.points = []
        for qk in q:
            pin.framesForwardKinematics(robot.model, data, qk)
            self.points.append(data.oMf[fid].translation.copy())
        self.t = t

    def position(self, t: float) -> np.ndarray:
        k = int(np.argmin(np.abs(self.t - t)))
        shift = [0.0, 0.003, 0.004] if t >= 0.5 else [0.05, 0.0, 0.0]  # 5 mm late, 50 mm early
        return self.points[k] + np.array(shift)


def test_tool_path_error_is_the_largest_distance_after_settling(
    panda: fj.FlexibleJointRobot,
) -> None:
    t = np.linspace(0.0, 1.0, 11)
    q = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.6]) + 0.05 * np.sin(np.outer(t, np.arange(7)))
    log = _log(t, q, np.full((11, 1), 10.0), np.full((11, 1), 10.0))
    path = _Offset(panda, q, t)
    system = fj.ConstrainedRobot(panda, fj.table_under(panda, "panda_hand_tcp", q[0])[0])
    assert fj.tool_path_error(log, system, path, settle=0.5) == pytest.approx(0.005, abs=1e-12)
    assert fj.tool_path_error(log, panda, path, "panda_hand_tcp", 0.0) == pytest.approx(0.05)

    class Reference:  # a task-space reference: .path and .frame
        frame = "panda_hand_tcp"

    ref = Reference()
    ref.path = path  # type: ignore[attr-defined]
    assert fj.tool_path_error(log, panda, ref, settle=0.5) == pytest.approx(0.005, abs=1e-12)
    with pytest.raises(fj.loop.RunLogError, match=r"ends at t = 1.000 s, before settle = 2.0 s"):
        fj.tool_path_error(log, system, path, settle=2.0)
    with pytest.raises(fj.loop.RunLogError, match="path must have position.*got float"):
        fj.tool_path_error(log, system, 0.05)
    with pytest.raises(fj.loop.RunLogError, match="give frame="):
        fj.tool_path_error(log, panda, path)
    with pytest.raises(fj.loop.RunLogError, match="settle must be a finite time >= 0"):
        fj.tool_path_error(log, system, path, settle=-1.0)


def test_relative_force_error_after_settling() -> None:
    t = np.linspace(0.0, 1.0, 11)
    lam = np.full((11, 1), 10.0)
    lam[2] = 30.0  # before settle: not counted
    lam[8] = 10.05  # 0.5 % of 10 N
    log = _log(t, np.zeros((11, 2)), lam, np.full((11, 1), 10.0))
    assert relative_force_error(log, settle=0.5) == pytest.approx(0.005, rel=1e-9)
    assert relative_force_error(log, settle=0.0) == pytest.approx(2.0)
    with pytest.raises(fj.loop.RunLogError, match="lambda_d is 0"):
        relative_force_error(_log(t, np.zeros((11, 2)), lam, np.zeros((11, 1))), 0.5)


# ------------------------------------------------------------- README quick start
def _quick_start() -> str:
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = text.split("\n## Quick start\n", 1)[1].split("\n## ", 1)[0]
    blocks = section.split("```python\n")
    assert len(blocks) == 2, "the quick start has one python block"
    return blocks[1].split("```", 1)[0]


@pytest.mark.slow  # the README quick start: a Panda design and run
def test_the_readme_quick_start_runs_as_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    code = _quick_start()
    assert 8 <= len([line for line in code.splitlines() if line.strip()]) <= 16  # about 10 lines
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md (quick start)", "exec"), {"__name__": "__readme__"})
    printed = capsys.readouterr().out
    found = re.fullmatch(r"(\w+) (\d+\.\d+) mm (\d+\.\d+) %\n", printed)
    assert found, printed
    assert found.group(1) == "stable"
    assert float(found.group(2)) < 1.0  # the goal: < 1 mm with the known model
    assert float(found.group(3)) < 1.0  # and < 1 % of the force
