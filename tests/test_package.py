import ast
import importlib
import json
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import flexjoint as fj


def test_every_public_name_exists():
    missing = [name for name in fj.__all__ if not hasattr(fj, name)]
    assert missing == []


def test_all_has_no_duplicates():
    assert len(fj.__all__) == len(set(fj.__all__))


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


def test_ci_runs_exactly_the_readme_test_command():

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


#: What a user needs to build the paper's controllers, by role (independent of __all__):
#: all of it in flexjoint.controllers, the one-call part of it at the top too.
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
    "gains": ["MotionGains", "TorqueGains", "Gains", "check_gains", "GainCheck", "design_gains"],
    "references and trajectories": ["ConstrainedReference", "Polynomial", "Spline", "Trajectory"],
    "recipe": ["two_stage", "rigid_baseline", "Adaptation", "Robust", "own_model"],
}
AT_THE_TOP = {"two_stage", "Adaptation", "Robust", "design_gains", "ConstrainedReference"}
AT_THE_TOP |= {"Polynomial", "Spline"}


@pytest.mark.parametrize("role", sorted(USER_API))
def test_what_a_user_needs_is_in_flexjoint_controllers(role):
    from flexjoint import controllers

    for name in USER_API[role]:
        assert name in controllers.__all__, name
        assert (name in fj.__all__) == (name in AT_THE_TOP), name
        if name in AT_THE_TOP:  # the same object at both places
            assert getattr(fj, name) is getattr(controllers, name), name


def test_the_paper_controller_from_the_top_level_and_flexjoint_controllers(backend):
    # IRIS on its circle (docs/iris.md), the Section 4 move and gains (docs/scenario.md)
    radius = 0.3313305483867716
    q0 = np.array([-np.pi / 2, np.pi / 3])

    def system():
        return fj.ConstrainedRobot(fj.load_iris(), fj.Sphere("tool", radius=radius), q_ref=q0)

    plant = fj.Plant(system(), backend=backend)
    model = fj.controllers.own_model(system())
    reference = fj.ConstrainedReference(model, fj.Polynomial([q0[0]], [0.17], 2.0), [10.0])
    gains = fj.controllers.Gains.make(
        2, 1, K_lD=2.0, Lambda_l=25.0, k_I=10.0, K_tD=(0.015, 0.012), Lambda_t=(20.0, 25.0)
    )
    assert fj.controllers.check_gains(gains.motion, gains.torque).ok
    controller = fj.two_stage(model, reference, gains, backend=backend)
    assert isinstance(controller, fj.controllers.TwoStageController)
    assert isinstance(controller.motion, fj.controllers.ConstrainedMotionStage)
    assert isinstance(controller.torque, fj.controllers.JointTorqueStage)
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


# ------------------------------------------------------------ the public API, by package
ROOT = Path(__file__).resolve().parents[1]
PACKAGES = sorted(
    ".".join(init.parent.relative_to(ROOT).parts)
    for init in (ROOT / "flexjoint").rglob("__init__.py")
)
#: The top level holds what README.md and the notebooks use: a user can hold it in their head.
TOP_LEVEL_AIM = 40


def _literal_all(package: str) -> list[str]:
    """The package ``__init__``'s ``__all__``, read from its source: it must be a literal list."""
    init = ROOT.joinpath(*package.split("."), "__init__.py")
    for node in ast.parse(init.read_text()).body:
        targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            value = node.value  # type: ignore[union-attr]
            assert isinstance(value, ast.List), f"{package}.__all__ is not a literal list"
            assert all(isinstance(e, ast.Constant) and isinstance(e.value, str) for e in value.elts)
            return [e.value for e in value.elts]  # type: ignore[union-attr]
    raise AssertionError(f"{package}/__init__.py has no explicit __all__")


def test_the_top_level_is_small_and_has_sensors():
    assert len(fj.__all__) <= TOP_LEVEL_AIM, len(fj.__all__)
    from flexjoint.sensors import Sensors

    assert fj.Sensors is Sensors


@pytest.mark.parametrize("package", PACKAGES)
def test_every_package_has_an_explicit_all_of_names_it_has(package):
    names = _literal_all(package)
    module = importlib.import_module(package)
    assert list(module.__all__) == names
    assert len(names) == len(set(names)), f"{package}.__all__ has duplicates"
    missing = [name for name in names if not hasattr(module, name)]
    assert missing == [], f"{package}.__all__ names what it does not have"


def test_every_top_level_name_is_in_its_subpackage_too():
    # leaving the top level never makes a name harder to reach than its subpackage
    for name in fj.__all__:
        if name == "__version__":
            continue
        module = getattr(fj, name).__module__
        packages = [p for p in PACKAGES if p != "flexjoint" and module.startswith(p + ".")]
        home = max(packages, key=len) if packages else module  # exceptions, _version
        if home == "flexjoint.controllers.tuning":  # a namespace of modules, not of names
            home = "flexjoint.controllers"
        holder = importlib.import_module(home)
        assert name in getattr(holder, "__all__", ()), f"{name} is not in {home}.__all__"
        assert getattr(holder, name) is getattr(fj, name), name


#: ``fj.NAME`` and ``flexjoint.NAME`` in the user-facing text: README, docs pages, notebooks.
USE = re.compile(r"(?<![\w./-])(?:fj|flexjoint)\.([A-Za-z_]\w*)")


def _user_text() -> dict[str, str]:
    texts = {"README.md": (ROOT / "README.md").read_text()}
    texts |= {f"docs/{p.name}": p.read_text() for p in sorted((ROOT / "docs").glob("*.md"))}
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        cells = json.loads(path.read_text())["cells"]
        texts[f"notebooks/{path.name}"] = "\n".join("".join(c["source"]) for c in cells)
    return texts


def test_every_top_level_name_the_readme_docs_and_notebooks_use_is_public():
    submodules = {m.name for m in pkgutil.iter_modules(fj.__path__)}
    wrong = [
        (where, name)
        for where, text in _user_text().items()
        for name in sorted(set(USE.findall(text)))
        if name not in fj.__all__ and name not in submodules
    ]
    assert wrong == [], "used as flexjoint.NAME but not in flexjoint.__all__ (nor a subpackage)"
    used = {name for text in _user_text().values() for name in USE.findall(text)}
    assert {"simulate", "two_stage", "Plant", "ConstrainedRobot"} <= used  # the scan sees them
