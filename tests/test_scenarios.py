"""Named scenarios: they build, they fail clearly, and Panda on its table works.

The tests that build a scenario run on both backends (the ``backend`` fixture) and
check that its plant and controller are on the backend asked for.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SLOW_ON_PYTHON

import flexjoint as fj
from flexjoint.scenarios import SCENARIOS, build, get_scenario
from flexjoint.scenarios.errors import ScenarioError


def _build(name: str, duration: float, backend: str, **options: object):
    b = build(name, duration, backend=backend, **options)
    assert b.plant.backend == backend
    assert b.controller.native == (backend == "native")
    return b


@pytest.mark.slow  # every scenario designed and built (about 30 designs), each backend
def test_every_scenario_builds(backend: str) -> None:
    for name in SCENARIOS:
        options: dict[str, str] = {}
        b = _build(name, 0.01, backend, **options)
        assert b.metadata["scenario"] == name
        n, nf = b.plant.n, b.plant.robot.n_flexible  # rigid joints have no rotor state
        assert b.x0.shape == (2 * n + 2 * nf,)


def test_unknown_scenario() -> None:
    with pytest.raises(ScenarioError, match="unknown scenario 'iris-nope'.*iris-known"):
        get_scenario("iris-nope")


@SLOW_ON_PYTHON
def test_panda_table_presses_and_tracks(backend: str) -> None:
    b = _build("panda-table", 1.5, backend)
    log = fj.simulate(b.plant, b.controller, b.x0, b.duration, metadata=b.metadata)
    assert log.metadata["plant_backend"] == log.metadata["controller_backend"] == backend
    assert log.q.shape[1] == 7
    late = log.t > 1.0
    # pressing with the desired normal force once the force loop has settled
    assert np.abs(log.lam[late, 0] - 10.0).max() < 0.5
    # the hand follows the circle (joint error well below a degree)
    assert np.abs(log.q - log.q_des).max() < np.deg2rad(0.5)
    assert np.abs(log.psi).max() < 1e-8


def test_panda_adaptive_runs_with_a_wrong_model(backend: str) -> None:
    b = _build("panda-table-adaptive", 0.3, backend)
    assert not np.allclose(b.controller.state.P_hat, b.plant.robot.inertial_parameters())
    log = fj.simulate(b.plant, b.controller, b.x0, b.duration, raise_on_divergence=False)
    assert log.status == "completed"


@SLOW_ON_PYTHON
def test_ur5_rigid_wrist_presses_and_tracks(backend: str) -> None:
    b = _build("ur5-rigid-wrist", 1.5, backend)
    robot = b.plant.robot
    assert robot.rigid_joints == ("wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
    assert b.x0.shape == (18,) and b.controller.torque.gains.K_tD.shape == (3,)
    log = fj.simulate(b.plant, b.controller, b.x0, b.duration, metadata=b.metadata)
    assert log.metadata["plant_backend"] == log.metadata["controller_backend"] == backend
    late = log.t > 1.0
    assert np.abs(log.lam[late, 0] - 10.0).max() < 0.5
    assert np.abs(log.q - log.q_des).max() < np.deg2rad(0.5)
    assert np.abs(log.psi).max() < 1e-8
