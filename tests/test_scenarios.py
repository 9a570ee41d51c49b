"""Named scenarios: they build, they fail clearly, and Panda on its table works."""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.exceptions import ScenarioError
from flexjoint.scenarios import SCENARIOS, build, get_scenario


def test_every_scenario_builds() -> None:
    for name in SCENARIOS:
        b = build(name, 0.01)
        assert b.metadata["scenario"] == name
        assert b.x0.shape == (4 * b.plant.n,)


def test_unknown_scenario() -> None:
    with pytest.raises(ScenarioError, match="unknown scenario 'iris-nope'.*iris-known"):
        get_scenario("iris-nope")


def test_panda_table_presses_and_tracks() -> None:
    b = build("panda-table", 1.5)
    log = fj.simulate(b.plant, b.controller, b.x0, b.duration, metadata=b.metadata)
    assert log.q.shape[1] == 7
    late = log.t > 1.0
    # pressing with the desired normal force once the force loop has settled
    assert np.abs(log.lam[late, 0] - 10.0).max() < 0.5
    # the hand follows the circle (joint error well below a degree)
    assert np.abs(log.q - log.q_des).max() < np.deg2rad(0.5)
    assert np.abs(log.psi).max() < 1e-8


def test_panda_adaptive_runs_with_a_wrong_model() -> None:
    b = build("panda-table-adaptive", 0.3)
    assert not np.allclose(b.controller.motion.parameters, b.plant.robot.inertial_parameters())
    log = fj.simulate(b.plant, b.controller, b.x0, b.duration, raise_on_divergence=False)
    assert log.status == "completed"
