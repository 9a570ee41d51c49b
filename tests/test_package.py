import importlib
import inspect
import subprocess
import sys

import numpy as np
import pytest

import flexjoint as fj
from flexjoint import exceptions


def test_every_public_name_exists():
    missing = [name for name in fj.__all__ if not hasattr(fj, name)]
    assert missing == []


def test_all_has_no_duplicates():
    assert len(fj.__all__) == len(set(fj.__all__))


def test_every_exception_is_at_the_top_level():
    assert set(exceptions.__all__) <= set(fj.__all__)
    for name in exceptions.__all__:
        assert getattr(fj, name) is getattr(exceptions, name)


def test_importing_flexjoint_warns_about_nothing():
    code = "import warnings; warnings.simplefilter('error', DeprecationWarning); "
    code += "import flexjoint as fj; "
    code += "[getattr(fj, n) for n in fj.__all__]"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_version_is_a_dotted_string():
    assert isinstance(fj.__version__, str)
    parts = fj.__version__.split(".")
    assert len(parts) >= 2 and all(p.isdigit() for p in parts[:2])
    assert fj.__version__ == importlib.import_module("flexjoint._version").__version__


def test_every_exception_derives_from_flexjointerror():
    classes = [
        obj
        for name in exceptions.__all__
        if inspect.isclass(obj := getattr(exceptions, name)) and issubclass(obj, BaseException)
    ]
    assert len(classes) == len(exceptions.__all__)
    for cls in classes:
        if issubclass(cls, Warning):  # warnings are not errors: one class, a UserWarning
            assert cls is exceptions.AssumptionWarning and issubclass(cls, UserWarning)
        elif issubclass(cls, Exception):
            assert issubclass(cls, fj.FlexJointError), cls
    # the one exception that is not an Exception: Ctrl-C must not be swallowed by `except Exception`
    others = [cls for cls in classes if not issubclass(cls, Exception)]
    assert others == [exceptions.SimulationInterrupted]
    assert issubclass(exceptions.SimulationInterrupted, KeyboardInterrupt)


def test_specific_exception_families():
    assert issubclass(fj.UnknownNameError, fj.RobotModelError)
    assert issubclass(fj.UnknownNameError, KeyError)
    for cls in (fj.UnreachableConstraintError, fj.SingularConstraintError, fj.OffConstraintError):
        assert issubclass(cls, fj.ConstraintError)
    assert issubclass(fj.DivergenceError, fj.SimulationError)
    # KeyError's str() would add quotes; the message must read as written
    assert str(fj.UnknownNameError("frame 'x' does not exist")) == "frame 'x' does not exist"


def test_divergence_error_carries_time_signal_and_log():
    err = fj.DivergenceError("boom", time=1.5, signal="dq", log="LOG")
    assert (err.time, err.signal, err.log, str(err)) == (1.5, "dq", "LOG", "boom")


def test_ci_runs_exactly_the_readme_test_command():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text().splitlines()
    ci = (root / ".ci" / "run").read_text().splitlines()
    marker = "pip install -q -e '.[test]'"
    readme_commands = [line for line in readme if marker in line]
    ci_commands = [line for line in ci if marker in line and not line.startswith("#")]
    assert len(readme_commands) == 1 and ci_commands == readme_commands
    command = readme_commands[0]
    for step in ("ruff check .", "ruff format --check .", "mypy flexjoint", "pytest -q"):
        assert f".venv/bin/{step}" in command or f"-m {step}" in command, step


#: What a user needs to build the paper's controllers, by role (independent of __all__).
USER_API = {
    "composed controllers": ["TwoStageController", "RigidBaselineController"],
    "stages": [
        "ConstrainedMotionStage",
        "AdaptiveMotionStage",
        "RigidMotionStage",
        "JointTorqueStage",
        "RobustTorqueStage",
    ],
    "stage interfaces": ["MotionStage", "TorqueStage", "MotionTerms", "ControllerState"],
    "gains": ["MotionGains", "TorqueGains", "Gains", "check_gains", "GainCheck"],
    "references and trajectories": ["ConstrainedReference", "Polynomial", "Spline", "Trajectory"],
    "recipe": ["two_stage", "rigid_baseline", "Adaptation", "Robust", "own_model"],
}


@pytest.mark.parametrize("role", sorted(USER_API))
def test_what_a_user_needs_is_at_the_top_level(role):
    from flexjoint import controllers

    for name in USER_API[role]:
        assert name in fj.__all__, name
        if name in controllers.__all__:  # the same object as in flexjoint.controllers
            assert getattr(fj, name) is getattr(controllers, name), name


def test_the_paper_controller_from_top_level_names_only(backend):
    # IRIS on its circle (docs/iris.md), the Section 4 move and gains (docs/scenario.md)
    radius = 0.3313305483867716
    q0 = np.array([-np.pi / 2, np.pi / 3])

    def system():
        return fj.ConstrainedRobot(fj.load_iris(), fj.Sphere("tool", radius=radius), q_ref=q0)

    plant = fj.Plant(system(), backend=backend)
    model = fj.own_model(system())
    reference = fj.ConstrainedReference(model, fj.Polynomial([q0[0]], [0.17], 2.0), [10.0])
    gains = fj.Gains.make(
        2, 1, K_lD=2.0, Lambda_l=25.0, k_I=10.0, K_tD=(0.015, 0.012), Lambda_t=(20.0, 25.0)
    )
    assert fj.check_gains(gains.motion, gains.torque).ok
    controller = fj.two_stage(model, reference, gains, backend=backend)
    assert isinstance(controller, fj.TwoStageController)
    assert isinstance(controller.motion, fj.ConstrainedMotionStage)
    assert isinstance(controller.torque, fj.JointTorqueStage)
    log = fj.simulate(plant, controller, plant.state(q0), 0.02)
    assert log.metadata["plant_backend"] == log.metadata["controller_backend"] == backend
    assert len(log) == 21 and np.all(np.isfinite(log.u))


#: The names of the deprecation shims (removed before any release): they are gone, not hidden.
REMOVED = {
    "flexjoint": [
        "rk4_step",
        "integrate_interval",
        "reflect",
        "default_drive",
        "RobotSource",
        "ConstraintKinematics",
    ],
    "flexjoint.controllers": [
        "ConstrainedMotionController",
        "AdaptiveMotionController",
        "RigidMotionController",
        "JointTorqueController",
        "RobustTorqueController",
    ],
    "flexjoint.native": ["system_arrays"],
}


@pytest.mark.parametrize("module", sorted(REMOVED))
def test_the_deprecated_names_are_gone(module):
    mod = importlib.import_module(module)
    for name in REMOVED[module]:
        assert not hasattr(mod, name), f"{module}.{name}"
    assert not hasattr(mod, "__getattr__")  # no module-level lookup hook is left
