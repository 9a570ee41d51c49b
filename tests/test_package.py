import importlib
import inspect
import subprocess
import sys
import warnings

import pytest

import flexjoint as fj
from flexjoint import exceptions

#: Plumbing that left the top level, and where it lives now (kept working for one release).
MOVED = {
    "rk4_step": "flexjoint.integrators",
    "integrate_interval": "flexjoint.integrators",
    "reflect": "flexjoint.drives",
    "default_drive": "flexjoint.robot",
    "RobotSource": "flexjoint.robot",
    "ConstraintKinematics": "flexjoint.reduced",
}


def test_every_public_name_exists():
    missing = [name for name in fj.__all__ if not hasattr(fj, name)]
    assert missing == []


def test_all_has_no_duplicates():
    assert len(fj.__all__) == len(set(fj.__all__))


def test_every_exception_is_at_the_top_level():
    assert set(exceptions.__all__) <= set(fj.__all__)
    for name in exceptions.__all__:
        assert getattr(fj, name) is getattr(exceptions, name)


@pytest.mark.parametrize("name", sorted(MOVED))
def test_moved_names_warn_and_are_the_same_object(name):
    module = MOVED[name]
    assert name not in fj.__all__
    with pytest.warns(DeprecationWarning, match=f"flexjoint.{name} is deprecated.*{module}.{name}"):
        old = getattr(fj, name)
    assert old is getattr(importlib.import_module(module), name)


def test_from_import_of_a_moved_name_warns_too():
    with pytest.warns(DeprecationWarning, match="use flexjoint.integrators.rk4_step"):
        from flexjoint import rk4_step
    from flexjoint.integrators import rk4_step as new

    assert rk4_step is new


def test_unknown_names_are_attribute_errors_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(AttributeError, match="no attribute 'rk5_step'"):
            _ = fj.rk5_step  # type: ignore[attr-defined]
        assert not hasattr(fj, "nothing_here")


def test_importing_flexjoint_warns_about_nothing():
    # the public names themselves never go through the deprecation path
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
        if issubclass(cls, Exception):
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
