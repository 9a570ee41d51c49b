"""A sweep spec checked against the scenarios it drives, on the client, before any run.

:func:`check_spec_parameters` refuses, naming the parameter, the value and the
scenario (with the options that scenario takes):

* an ``option.NAME`` the scenario does not take or would ignore
  (:meth:`~flexjoint.scenarios.base.Scenario.accepted_options`), a ``model.*``
  parameter for a scenario without a model error, a ``gains.NAME`` its
  controller does not use;
* every value of a ``sim.*`` parameter that ``simulate`` would refuse (the same
  checks, :func:`~flexjoint.loop.checks.check_settings`), and every value
  of a ``model.*`` one that :class:`~flexjoint.scenarios.model_error.ModelError`
  would refuse; a gain that is not a finite number.

Grid values and fixed values are checked one by one; a random axis by its
bounds (``low``, ``high``; a normal by its mean). :func:`check_runs` refuses two
identical runs, behind the spec's own duplicate checks.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

from flexjoint.exceptions import FlexJointError
from flexjoint.loop.checks import check_settings, tolerance
from flexjoint.loop.native_loop import LOOPS
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.scenarios.model_error import ModelError
from flexjoint.sweeps.axes import Distribution, Grid, repeated
from flexjoint.sweeps.errors import SweepSpecError
from flexjoint.sweeps.execute import scenario_of
from flexjoint.sweeps.params import GAIN_NAMES
from flexjoint.sweeps.spec import Run, SweepSpec

#: ``sim.*`` keywords that take an object, not a TOML value.
SIM_OBJECTS: tuple[str, ...] = ("bounds", "sensors")


def _values(spec: SweepSpec) -> Iterator[tuple[str, Any, str]]:
    """(parameter, value, where) of every value the spec gives a parameter."""
    for axis in spec.axes:
        if isinstance(axis, Grid):
            for i, v in enumerate(axis.values):
                yield axis.name, v, f"value {i} of axis {axis.name!r}"
        elif isinstance(axis, Distribution):
            ends = (axis.a,) if axis.kind == "normal" else (axis.a, axis.b)
            for v in ends:
                yield axis.name, v, f"a bound of the random axis {axis.name!r}"
    for name, value in spec.fixed:
        yield name, value, f"the fixed parameter {name!r}"


def check_value(name: str, value: Any) -> None:
    """Refuse a value ``simulate`` or the model error would refuse (a FlexJointError)."""
    space, _, key = name.partition(".")
    if space == "sim":
        if key in SIM_OBJECTS:
            raise SweepSpecError(f"parameter {name!r} takes an object, not a value in a spec")
        if key == "loop" and value not in LOOPS:
            raise SweepSpecError(f"unknown loop {value!r}; use one of {list(LOOPS)}")
        if key == "project_start" and not isinstance(value, bool):
            raise SweepSpecError(f"project_start must be true or false, got {value!r}")
        if key in ("integrator", "max_step", "start_tolerance"):
            check_settings(**{key: value})
        if key in ("rtol", "atol"):
            tolerance(value, key)
    elif space == "model":
        ModelError(**{key: value})
    elif space == "gains" and (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not math.isfinite(value)
        or value < 0
    ):
        raise SweepSpecError(f"a gain must be a finite number >= 0, got {value!r}")


def check_scenario(scenario: str, names: tuple[str, ...], duration: float) -> None:
    """Refuse parameters the scenario does not take or would ignore."""
    s = scenario_of(scenario, duration)
    accepted = s.accepted_options()
    spelled = {"model_error": "model.*", "gains": "gains.*"}
    takes = "it takes " + ", ".join(spelled.get(o, f"option.{o}") for o in accepted or ())
    for name in names:
        space, _, key = name.partition(".")
        needed = {"option": key, "model": "model_error", "gains": "gains"}.get(space)
        if needed is not None and accepted is not None and needed not in accepted:
            what = f"option {key!r}" if space == "option" else f"the {space}.* parameters"
            raise SweepSpecError(
                f"parameter {name!r}: scenario {scenario!r} does not take {what} (its runs "
                f"would ignore it); {takes}"
            )
        used = s.gain_names if s.gain_names is not None else GAIN_NAMES
        if space == "gains" and key not in used:
            raise SweepSpecError(
                f"parameter {name!r}: the controller of scenario {scenario!r} does not use the "
                f"gain {key!r} (its runs would ignore it); it uses {list(used)}"
            )


def check_spec_parameters(spec: SweepSpec) -> None:
    """Every parameter of ``spec`` against every scenario, and every value (see the module).

    Raises
    ------
    SweepSpecError
        Naming the parameter, the value or the scenario, and what is accepted.
    """
    for scenario in spec.scenarios:
        try:
            check_scenario(scenario, spec.parameters, spec.duration)
        except ScenarioError as exc:  # an unknown name, an unimportable builder
            raise SweepSpecError(str(exc)) from None
    for name, value, where in _values(spec):
        try:
            check_value(name, value)
        except FlexJointError as exc:
            raise SweepSpecError(
                f"{where} ({name} = {value!r}) would fail every run it is in: {exc}"
            ) from None


def check_runs(runs: Sequence[Run]) -> None:
    """Refuse two identical runs (the same ``run_id``: scenario, duration and parameters).

    A defence behind the spec's own checks (a scenario, a parameter or a grid value
    given twice is refused by :class:`~flexjoint.sweeps.spec.SweepSpec` and
    :class:`~flexjoint.sweeps.axes.Grid` first, with the same :func:`repeated`).

    Raises
    ------
    SweepSpecError
        Naming the two runs, their scenario and parameters.
    """
    twice = repeated(r.run_id for r in runs)
    if twice is not None:
        a, b = runs[twice[0]], runs[twice[1]]
        raise SweepSpecError(
            f"runs {a.index} and {b.index} are the same run (scenario {a.scenario!r}, parameters "
            f"{a.params}): every run of a sweep must differ in its scenario or a parameter; "
            "check the spec's axes and fixed values"
        )


__all__ = ["SIM_OBJECTS", "check_runs", "check_scenario", "check_spec_parameters", "check_value"]
