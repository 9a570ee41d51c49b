import importlib
import inspect

import flexjoint as fj
from flexjoint import exceptions


def test_every_public_name_exists():
    missing = [name for name in fj.__all__ if not hasattr(fj, name)]
    assert missing == []


def test_all_has_no_duplicates():
    assert len(fj.__all__) == len(set(fj.__all__))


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
