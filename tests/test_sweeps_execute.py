"""One sweep run as a worker executes it: the metrics of the run, or why it failed."""

from __future__ import annotations

import pytest

from flexjoint.analysis.metrics import run_metrics
from flexjoint.scenarios import build
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.scenarios.model_error import ModelError
from flexjoint.sweeps.execute import execute, scenario_of, simulate_run


def test_a_run_gives_the_metrics_of_the_same_run_made_directly() -> None:
    task = {"scenario": "iris-known", "duration": 0.3, "settle": 0.1, "params": {"model.size": 0.2}}
    row = execute(task)
    direct = build("iris-known", 0.3, model_error=ModelError(size=0.2)).simulate(progress=False)
    m = run_metrics(direct, 0.1)
    assert row["error"] is None and row["status"] == m.status
    assert row["max_tracking_error"] == m.max_tracking_error
    assert row["max_force_error"] == m.max_force_error
    assert row["max_input"] == m.max_input and row["t_end"] == m.duration
    assert row["wall_s"] > 0


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"option.order": 7}, "TrajectoryError: order must be 5 (quintic) or 9 (C^4), got 7"),
        ({"model.size": 1.5}, "ScenarioError: ModelError.size must be in [0, 1)"),
        ({"option.speed": 2}, "does not take option(s) ['speed']"),
    ],
)
def test_a_run_that_raises_is_a_failed_row(params, message) -> None:
    row = execute({"scenario": "iris-known", "duration": 0.2, "settle": 0.1, "params": params})
    assert row["status"] == "failed"
    assert message in row["error"]


def test_user_builders() -> None:
    s = scenario_of("sweep_builders:slow", 0.2)
    assert s.name == "sweep_builders:slow" and s.duration == 0.2
    log = simulate_run("sweep_builders:slow", 0.2, {"option.tag": 1})
    assert log.metadata["sweep_parameters"] == {"option.tag": 1}
    with pytest.raises(ScenarioError, match="sweep_builders has no function 'nope'"):
        scenario_of("sweep_builders:nope", 0.2)
    with pytest.raises(ScenarioError, match="cannot import module 'no_such_mod'"):
        scenario_of("no_such_mod:f", 0.2)
    with pytest.raises(ScenarioError, match="unknown scenario 'iris-nope'"):
        scenario_of("iris-nope", 0.2)


def test_a_user_builder_may_take_an_option_named_duration() -> None:
    # was a TypeError of Scenario.build ("multiple values for argument 'duration'")
    log = simulate_run("sweep_builders:timed", 0.2, {"option.duration": 3.0})
    assert log.metadata["builder_duration"] == 3.0 and log.metadata["duration"] == 0.2


def test_a_batch_reuses_a_shared_build_and_gives_the_fresh_runs_metrics() -> None:
    from flexjoint.sweeps import execute as ex

    ex._BUILT.clear()
    base = {"scenario": "iris-known", "duration": 0.3, "settle": 0.1}
    params = [{"sim.max_step": 1e-4}, {"sim.max_step": 2.5e-4}, {"sim.max_step": 1e-4}]
    rows = ex.execute_batch([{**base, "params": p} for p in params])
    assert len(ex._BUILT) == 1  # one build shared by the three runs (only sim.* differ)
    fresh = [execute({**base, "params": p}) for p in params]  # each built afresh
    keys = ("status", "max_tracking_error", "max_force_error", "max_input", "t_end")
    for row, alone in zip(rows, fresh, strict=True):
        assert {k: row[k] for k in keys} == {k: alone[k] for k in keys}
        assert 0 < row["sim_s"] <= row["wall_s"]
    assert rows[0]["max_tracking_error"] == rows[2]["max_tracking_error"]
    assert rows[0]["max_tracking_error"] != rows[1]["max_tracking_error"]  # the step mattered


def test_a_batch_keeps_separate_builds_apart_and_bounded() -> None:
    from flexjoint.sweeps import execute as ex

    ex._BUILT.clear()
    tasks = [
        {"scenario": "iris-known", "duration": 0.2, "settle": 0.1, "params": {"model.size": s}}
        for s in [0.01 * i for i in range(ex.BUILT_ENTRIES + 2)]
    ]
    rows = ex.execute_batch(tasks)
    assert len(ex._BUILT) == ex.BUILT_ENTRIES
    assert len({r["max_tracking_error"] for r in rows}) == len(rows)  # each its own model
