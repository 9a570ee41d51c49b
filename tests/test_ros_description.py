"""flexjoint.ros.description: the run options of a node as a file or ROS parameters."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from flexjoint.cli import main
from flexjoint.ros.command import add_ros_parsers
from flexjoint.ros.description import RunDescription, defaults
from flexjoint.ros.errors import RosError
from flexjoint.scenarios import build


def _parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_ros_parsers(parser.add_subparsers(dest="command"))
    return parser.parse_args(list(argv))


def test_the_options_are_those_of_simulate():
    d = RunDescription.from_args(_parse("ros-control", "--robot", "ur5", "--surface", "sphere"))
    assert d.options["robot"] == "ur5" and d.options["surface"] == "sphere"
    assert d.options["scenario"] is None and d.options["force"] == 10.0
    assert set(d.options) == set(defaults())


def test_a_file_round_trips_and_the_command_line_wins(tmp_path):
    path = tmp_path / "run.json"
    RunDescription({"scenario": "iris-known", "duration": 1.5, "backend": "python"}).save(path)
    assert json.loads(path.read_text())["duration"] == 1.5
    d = RunDescription.from_args(_parse("ros-sim", "--description", str(path), "--duration", "3"))
    assert d.options["scenario"] == "iris-known" and d.options["backend"] == "python"
    assert d.options["duration"] == 3.0


def test_parameters_round_trip_with_none_as_empty():
    d = RunDescription({"robot": "panda", "force": 5.0, "q0": None})
    p = d.parameters()
    assert p["scenario"] == "" and p["q0"] == "" and p["order"] == 0 and p["duration"] == 0.0
    assert "package_dirs" not in p  # a list: from the command line or the file only
    assert RunDescription({"scenario": "iris-known"}).with_parameters(p) == d


def test_the_description_builds_what_simulate_runs():
    built = RunDescription({"scenario": "iris-known", "duration": 0.5}).build()
    assert built.duration == 0.5 and built.metadata["scenario"] == "iris-known"
    np.testing.assert_array_equal(built.x0, build("iris-known", 0.5).x0)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"scenario": "iris-known", "robot": "ur5"}, "exactly one of scenario"),
        ({}, "exactly one of scenario"),
        ({"scenario": "iris-known", "colour": "red"}, r"unknown run option\(s\) \['colour'\]"),
    ],
)
def test_bad_descriptions_are_refused(options, match):
    with pytest.raises(RosError, match=match):
        RunDescription(options)


def test_bad_files_are_refused(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(RosError, match="is not JSON"):
        RunDescription.load(bad)
    with pytest.raises(RosError, match="cannot read the description"):
        RunDescription.load(tmp_path / "missing.json")
    bad.write_text("[1, 2]")
    with pytest.raises(RosError, match="must be a JSON object"):
        RunDescription.load(bad)


def test_a_file_and_a_scenario_together_are_refused(tmp_path, capsys):
    path = tmp_path / "run.json"
    RunDescription({"scenario": "iris-known"}).save(path)
    assert main(["ros-sim", "--description", str(path), "--scenario", "iris-known"]) == 2
    assert "not both" in capsys.readouterr().err
    assert main(["ros-control"]) == 2
    assert "give --scenario, --robot or --description" in capsys.readouterr().err
