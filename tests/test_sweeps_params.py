"""Sweep parameter names: what each namespace reaches, and the names refused."""

from __future__ import annotations

import pytest

from flexjoint.scenarios.model_error import ModelError
from flexjoint.sweeps.errors import SweepSpecError
from flexjoint.sweeps.params import check_name, run_keywords, sim_keywords


def test_each_namespace_reaches_its_keyword() -> None:
    builder, sim = run_keywords(
        {
            "model.size": 0.2,
            "model.pattern": 3,
            "model.stiffness": 1.4,
            "gains.K_lD": 4.0,
            "gains.Lambda_t": 20.0,
            "option.adaptation_gain": 0.05,
            "sim.integrator": "dopri5",
            "sim.max_step": 5e-5,
        }
    )
    assert builder == {
        "adaptation_gain": 0.05,
        "model_error": ModelError(size=0.2, pattern=3, stiffness=1.4),
        "gains": {"K_lD": 4.0, "Lambda_t": 20.0},
    }
    assert sim == {"integrator": "dopri5", "max_step": 5e-5}
    assert run_keywords({}) == ({}, {})  # no parameter: the scenario as it is


def test_sim_keywords_are_simulate_s_own() -> None:
    names = sim_keywords()
    assert "integrator" in names and "max_step" in names
    assert not {"on_tick", "progress", "metadata", "duration"} & set(names)


@pytest.mark.parametrize(
    ("name", "match"),
    [
        ("size", "a parameter is NAMESPACE.NAME"),
        ("model.", "a parameter is NAMESPACE.NAME"),
        ("robot.size", "a parameter is NAMESPACE.NAME"),
        ("model.weight", r"model.\* takes \['size', 'pattern'"),
        ("gains.kp", r"gains.\* takes \['K_lD'"),
        ("sim.progress", r"sim.\* takes"),
        ("option.gains", r"set from the gains.\* parameters"),
        ("option.model_error", r"set from the model.\* parameters"),
        ("option.two words", "is not a keyword name"),
    ],
)
def test_bad_names(name, match) -> None:
    with pytest.raises(SweepSpecError, match=match):
        check_name(name)
    assert check_name("option.anything_new") == "option.anything_new"  # builders decide
