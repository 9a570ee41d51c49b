"""Sweep specs: the TOML schema, the runs it names, stable run ids, clear errors."""

from __future__ import annotations

import hashlib
import json
import tomllib

import pytest

from flexjoint.sweeps.errors import SweepSpecError
from flexjoint.sweeps.spec import (
    EXAMPLE_TOML,
    load_spec,
    parse_spec,
    parse_spec_dict,
    spec_from_text,
)

BASE = """
[sweep]
scenario = "iris-known"
duration = 1.0
settle = 0.5
"""


def test_example_is_valid_and_has_16_iris_runs() -> None:
    spec = spec_from_text(EXAMPLE_TOML)
    runs = spec.runs()
    assert len(runs) == spec.size() >= 16
    assert all(r.scenario.startswith("iris-") for r in runs)
    assert len({r.run_id for r in runs}) == len(runs)


def test_run_id_is_a_hash_of_scenario_duration_and_parameters() -> None:
    spec = spec_from_text(BASE + '[axes."model.size"]\nvalues = [0.1, 0.2]\n')
    r = spec.runs()[1]
    text = json.dumps(
        {"scenario": "iris-known", "duration": 1.0, "params": {"model.size": 0.2}},
        sort_keys=True,
        separators=(",", ":"),
    )
    assert r.run_id == hashlib.sha256(text.encode()).hexdigest()[:16]
    assert r.params == {"model.size": 0.2} and r.index == 1


def test_nested_tables_equal_quoted_names_and_round_trip(tmp_path) -> None:
    quoted = BASE + '[fixed]\n"option.order" = 9\n[axes."gains.K_lD"]\nvalues = [1.0, 2.0]\n'
    nested = BASE + "[fixed.option]\norder = 9\n[axes.gains.K_lD]\nvalues = [1.0, 2.0]\n"
    a, b = spec_from_text(quoted), spec_from_text(nested)
    assert a.canonical() == b.canonical()
    assert [r.run_id for r in a.runs()] == [r.run_id for r in b.runs()]
    assert parse_spec_dict(json.loads(a.canonical())).canonical() == a.canonical()
    path = tmp_path / "s.toml"
    path.write_text(quoted)
    assert load_spec(path).canonical() == a.canonical()


def test_several_scenarios_are_an_axis_of_their_own() -> None:
    spec = spec_from_text(
        BASE.replace('"iris-known"', '["iris-known", "iris-nonadaptive"]')
        + '[axes."model.size"]\nvalues = [0.0, 0.1, 0.2]\n'
    )
    runs = spec.runs()
    assert [r.scenario for r in runs] == ["iris-known"] * 3 + ["iris-nonadaptive"] * 3
    assert len({r.run_id for r in runs}) == 6


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ('[axes."speed"]\nvalues = [1]\n', "unknown parameter 'speed'"),
        ('[axes."motor.size"]\nvalues = [1]\n', "unknown parameter 'motor.size'"),
        ('[axes."model.mass"]\nvalues = [1]\n', r"unknown parameter 'model.mass': model.\* takes"),
        ('[axes."gains.Kp"]\nvalues = [1]\n', r"unknown parameter 'gains.Kp': gains.\* takes"),
        ('[axes."sim.on_tick"]\nvalues = [1]\n', "unknown parameter 'sim.on_tick'"),
        ('[axes."option.gains"]\nvalues = [1]\n', r"set from the gains.\* parameters"),
        ('[axes."option.model_error"]\nvalues = [1]\n', r"set from the model.\* parameters"),
        ('[axes."model.size"]\nvalues = []\n', "'model.size': the grid is empty"),
        (
            '[axes."model.size"]\ndistribution = "uniform"\nlow = 0.5\nhigh = 0.1\n',
            "low < high, got low = 0.5",
        ),
        ('[axes."model.size"]\nvalues = [0.1, 0.1]\n', "values 0 and 1 are the same value"),
        ('[fixed]\n"model.size" = 0.1\n[axes."model.size"]\nvalues = [0.2]\n', "more than once"),
        ("[other]\nx = 1\n", r"unknown table\(s\) \['other'\]"),
        ('[fixed]\n"option.order" = [5, 9]\n', "must be a number, string or boolean"),
        ('[axes."model.size"]\nvalue = [1]\n', "needs exactly one of"),
    ],
)
def test_bad_specs(extra, match) -> None:
    with pytest.raises(SweepSpecError, match=match):
        spec_from_text(BASE + extra)


@pytest.mark.parametrize(
    ("sweep", "match"),
    [
        ({"duration": 1.0, "settle": 0.5}, "needs 'scenario'"),
        ({"scenario": "iris-known", "duration": 0.0, "settle": 0.0}, "duration must be > 0"),
        ({"scenario": "iris-known", "duration": 1.0, "settle": 1.0}, "settle must be >= 0 and <"),
        ({"scenario": "iris-known", "duration": "1", "settle": 0.5}, "duration must be a number"),
        ({"scenario": "iris-known", "duration": 1.0, "settle": 0.5, "samples": 0}, "samples must"),
        ({"scenario": "iris-known", "duration": 1.0, "settle": 0.5, "seed": -1}, "seed must"),
        ({"scenario": "iris-known", "duration": 1.0, "settle": 0.5, "time": 3}, "unknown key"),
        ({"scenario": [], "duration": 1.0, "settle": 0.5}, "give a scenario name"),
    ],
)
def test_bad_sweep_table(sweep, match) -> None:
    with pytest.raises(SweepSpecError, match=match):
        parse_spec({"sweep": sweep})


def test_unreadable_or_invalid_files(tmp_path) -> None:
    with pytest.raises(SweepSpecError, match="cannot read the sweep spec"):
        load_spec(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\n")
    with pytest.raises(SweepSpecError, match="is not valid TOML"):
        load_spec(bad)
    assert tomllib.loads(EXAMPLE_TOML)["sweep"]["scenario"] == "iris-adaptive-robust"
