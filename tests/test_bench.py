"""The benchmarks run (``flexjoint bench --quick``) and write well-formed rows.

No timing is asserted: the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest

from flexjoint.benchmarking import cases, command, report

#: The slow tier (README, Tests): the module runs ``flexjoint bench --quick`` once.
pytestmark = pytest.mark.slow

NUMERIC = ("median_us", "iqr_us", "p90_us", "n", "ratio")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    parser = argparse.ArgumentParser()
    command.add_bench_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(
        ["bench", "--quick", "--json", str(out / "bench.json"), "--plot", str(out / "scaling.png")]
    )
    assert args.func is command.run_bench
    assert command.run_bench(args) == 0
    return json.loads((out / "bench.json").read_text()), out


def test_rows_cover_every_robot_controller_and_metric(quick):
    result, _ = quick
    assert result["meta"]["mode"] == "quick"
    rows = result["rows"]
    keys = {(r["robot"], r["controller"], r["metric"]) for r in rows}
    assert len(keys) == len(rows), "one row per (robot, controller, metric)"
    for robot in cases.ROBOTS:
        for ctrl in cases.CONTROLLERS:
            assert (robot, ctrl, "step") in keys
            assert (robot, ctrl, "floor") in keys
    sims = [r for r in rows if r["metric"] == "sim"]
    assert {r["controller"] for r in sims} >= {"iris-known", "iris-adaptive-robust"}
    assert {r["integrator"] for r in sims} == {"rk4"}
    dopri = [r for r in rows if r["metric"] == "sim:dopri5"]
    assert {r["controller"] for r in dopri} == {r["controller"] for r in sims}
    chains = {r["n_joints"] for r in rows if r["robot"].startswith("chain-")}
    assert len(chains) >= 2


def test_every_value_is_finite_and_positive(quick):
    result, _ = quick
    for row in result["rows"]:
        for key in NUMERIC:
            assert key in row, (row, key)
        for key, value in row.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                assert math.isfinite(value) and value > 0, (row["robot"], row["controller"], key)
        assert isinstance(row["n"], int) and row["n"] >= 1


def test_ratio_is_step_over_floor(quick):
    result, _ = quick
    rows = {(r["robot"], r["controller"], r["metric"]): r for r in result["rows"]}
    for (robot, ctrl, metric), row in rows.items():
        if metric == "step":
            floor = rows[robot, ctrl, "floor"]
            assert row["ratio"] == pytest.approx(row["median_us"] / floor["median_us"])


def test_sensor_rows_compare_the_same_scenario_clean_and_noisy(quick):
    from flexjoint.benchmarking.sensing import SENSOR_CASES

    result, _ = quick
    rows = [r for r in result["rows"] if r["metric"] == "sensors"]
    assert {r["controller"] for r in rows} == set(SENSOR_CASES)
    for row in rows:
        assert row["ratio"] == pytest.approx(row["median_us"] / row["clean_us"])
    assert "| with sensors [us] |" in report.markdown(result)


def test_markdown_and_figure(quick):
    result, out = quick
    text = report.markdown(result)
    assert "| iris | two-stage |" in text and "| joints |" in text
    png = (out / "scaling.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_chain_urdf_is_a_valid_robot():
    case = cases.chain_case(3)
    assert case.n == 3 and case.kappa == 1
    assert all(case.plant.robot.model.inertias[j].mass > 0 for j in range(1, 4))


def test_the_cli_runs_the_benchmarking_command():
    """``flexjoint bench`` is flexjoint.benchmarking's command (tests/test_architecture.py checks
    that the core never imports it)."""
    from flexjoint.cli import build_parser

    args = build_parser().parse_args(["bench", "--quick", "--robots", "iris", "--no-sim"])
    assert args.func is command.run_bench
    assert args.robots == ["iris"] and args.no_sim and args.quick


def test_any_arm_is_timed_on_its_any_arm_scenario(capsys):
    """``--robots`` takes any example-robot-data name or URDF path; bad names stop it first."""
    from flexjoint.cli import main
    from flexjoint.scenarios.any_arm import arm_scenario

    result = command.run(quick=True, robots=["double_pendulum"], simulation=False, scaling=False)
    rows = result["rows"]
    assert {(r["robot"], r["controller"]) for r in rows if r["metric"] == "step"} == {
        ("double_pendulum", kind) for kind in cases.CONTROLLERS
    }
    case = cases.any_arm_case("double_pendulum")
    built = arm_scenario("double_pendulum")
    (mine,), (its,) = case.plant.system.constraints, built.plant.system.constraints
    assert mine.frame == its.frame
    np.testing.assert_array_equal(mine.point, its.point)
    np.testing.assert_array_equal(mine.normal, its.normal)
    assert case.q0.tolist() == built.metadata["q0"]
    assert main(["bench", "--quick", "--robots", "iris", "no_such_arm"]) == 2
    err = capsys.readouterr()
    assert "'no_such_arm' is neither a .urdf file nor an example-robot-data name" in err.err
    assert "| iris |" not in err.out  # nothing was timed
