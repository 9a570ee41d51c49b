"""The exception hierarchy: one base, the common errors at the top, the others with their package.

Every class is found from the source (:mod:`ast`), so an exception defined anywhere in the
package is checked: it derives from :class:`~flexjoint.exceptions.FlexJointError` (the one
warning and Ctrl-C's ``SimulationInterrupted`` aside), it is defined once, in
``flexjoint/exceptions.py``, ``flexjoint/files.py`` or a subpackage's ``errors.py``, and its
package exports it.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

import flexjoint as fj
from flexjoint import exceptions

PACKAGE = Path(__file__).resolve().parents[1] / "flexjoint"

#: The common errors, caught around loading and simulating: flexjoint/exceptions.py, the top.
COMMON = {
    "FlexJointError",
    "RobotModelError",
    "DriveError",
    "ConstraintError",
    "ControllerError",
    "SimulationError",
    "DivergenceError",
    "SimulationInterrupted",
    "AssumptionWarning",
}


def _module(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def exception_classes() -> list[tuple[str, str]]:
    """(module, class name) of every class in the package whose bases name an exception."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.ClassDef) and any(
                ast.unparse(base).endswith(("Error", "Exception", "Warning", "Interrupt"))
                for base in node.bases
            ):
                found.append((_module(path), node.name))
    return found


def test_the_scan_finds_the_exceptions():
    modules = {module for module, _ in exception_classes()}
    assert {"flexjoint.exceptions", "flexjoint.files", "flexjoint.sweeps.errors"} <= modules
    assert len(exception_classes()) >= 30


def test_no_exception_is_defined_twice():
    names = [name for _, name in exception_classes()]
    assert sorted(n for n in set(names) if names.count(n) > 1) == []


def test_exceptions_live_in_the_errors_modules():
    allowed = {"flexjoint.exceptions", "flexjoint.files"}
    elsewhere = [
        (module, name)
        for module, name in exception_classes()
        if module not in allowed and not module.endswith(".errors")
    ]
    assert elsewhere == []


@pytest.mark.parametrize(("module", "name"), exception_classes())
def test_every_exception_derives_from_flexjointerror(module, name):
    cls = getattr(importlib.import_module(module), name)
    if name == "AssumptionWarning":  # warnings are not errors: one class, a UserWarning
        assert issubclass(cls, UserWarning) and not issubclass(cls, fj.FlexJointError)
    elif name == "SimulationInterrupted":  # Ctrl-C must not be swallowed by `except Exception`
        assert issubclass(cls, KeyboardInterrupt) and not issubclass(cls, Exception)
    else:
        assert issubclass(cls, fj.FlexJointError), cls.__mro__


@pytest.mark.parametrize(("module", "name"), exception_classes())
def test_every_exception_is_exported_by_its_package(module, name):
    cls = getattr(importlib.import_module(module), name)
    if name in COMMON:
        assert module == "flexjoint.exceptions" and name in fj.__all__
        assert getattr(fj, name) is cls
        return
    assert name not in fj.__all__, f"{name} is not a common error: it lives in {module}"
    home = importlib.import_module(module.removesuffix(".errors"))
    internal = module == "flexjoint.taskspace.errors"  # IKFailure: turned into a user's error
    assert internal or (name in home.__all__ and getattr(home, name) is cls), (module, name)


def test_the_common_errors_are_exceptions_py():
    assert set(exceptions.__all__) == COMMON
    assert {name for module, name in exception_classes() if module == "flexjoint.exceptions"} == (
        COMMON
    )


def test_specific_exception_families():
    from flexjoint.controllers import GainError, NoGainsError, TrajectoryError
    from flexjoint.estimation import EstimatorError
    from flexjoint.model import AmbiguousNameError, TorqueLimitError, UnknownNameError
    from flexjoint.ros import RosError, RosUnavailableError
    from flexjoint.sweeps import SchedulerError, SweepError, SweepSpecError, SweepStoreError
    from flexjoint.system import (
        OffConstraintError,
        SingularConstraintError,
        UnreachableConstraintError,
    )

    assert issubclass(UnknownNameError, fj.RobotModelError) and issubclass(
        UnknownNameError, KeyError
    )
    assert issubclass(AmbiguousNameError, fj.RobotModelError)
    for cls in (UnreachableConstraintError, SingularConstraintError, OffConstraintError):
        assert issubclass(cls, fj.ConstraintError)
    assert issubclass(fj.DivergenceError, fj.SimulationError)
    assert issubclass(TorqueLimitError, fj.SimulationError)
    assert issubclass(NoGainsError, GainError) and issubclass(GainError, fj.ControllerError)
    assert issubclass(EstimatorError, fj.ControllerError)
    assert not issubclass(TrajectoryError, fj.ControllerError)
    for cls in (SweepSpecError, SweepStoreError, SchedulerError):
        assert issubclass(cls, SweepError)
    assert issubclass(RosUnavailableError, RosError)
    # KeyError's str() would add quotes; the message must read as written
    assert str(UnknownNameError("frame 'x' does not exist")) == "frame 'x' does not exist"


def test_divergence_error_carries_time_signal_and_log():
    err = fj.DivergenceError("boom", time=1.5, signal="dq", log="LOG")
    assert (err.time, err.signal, err.log, str(err)) == (1.5, "dq", "LOG", "boom")
