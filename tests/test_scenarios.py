"""Named scenarios: they build, they fail clearly, and Panda on its table works.

The tests that build a scenario run on both backends (the ``backend`` fixture) and
check that its plant and controller are on the backend asked for.
"""

from __future__ import annotations

from pathlib import Path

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


def test_sensor_scenarios_take_a_noise_factor_and_a_delay_the_estimator_is_told() -> None:
    preset = build("iris-known-sensors", 0.01)
    b = build("iris-known-sensors", 0.01, noise=2.0, delay=3)
    assert b.sensors is not None and preset.sensors is not None
    assert b.sensors.tau_s.noise == 2 * preset.sensors.tau_s.noise > 0
    assert b.sensors.lam.noise == 2 * preset.sensors.lam.noise > 0
    assert (b.sensors.q.delay, b.sensors.tau_s.delay, b.sensors.lam.delay) == (3, 3, 3)
    assert b.controller.estimator.delay == 3  # told: the run is not refused
    assert b.simulate(progress=False).metadata["estimator"]["delay"] == 3
    raw = build("iris-known-sensors", 0.01, delay=0, estimator="none")
    assert raw.sensors is not None and raw.sensors.q.delay == 0 and raw.controller.estimator is None


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"noise": -1.0}, "noise must be a factor in"),
        ({"noise": "high"}, "noise must be a factor in"),
        ({"delay": 1.5}, "delay must be a whole number of control ticks"),
        ({"delay": -2}, "delay must be a whole number of control ticks"),
    ],
)
def test_bad_sensor_options_are_refused_by_name(options: dict, message: str) -> None:
    with pytest.raises(fj.FlexJointError, match=message):
        build("iris-known-sensors", 0.01, **options)


def test_a_scenario_without_sensors_refuses_sensor_options() -> None:
    with pytest.raises(fj.FlexJointError, match="'iris-known' has no sensors: it takes no delay"):
        build("iris-known", 0.01, delay=2)


def test_the_estimator_study_spec_plans_its_144_runs(capsys: pytest.CaptureFixture[str]) -> None:
    """benchmarks/sweeps/sensor_study.toml (docs/results.md) is valid: every option checked."""
    from flexjoint.cli import main

    spec = Path(__file__).resolve().parents[1] / "benchmarks" / "sweeps" / "sensor_study.toml"
    assert main(["sweep", str(spec), "--dry-run", "--show", "144"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("144 runs")
    for scenario in ("iris-known-sensors", "panda-table-sensors"):
        for estimator in ("none", "kalman", "savgol"):
            assert f'{scenario} {{"option.estimator": "{estimator}"' in out
