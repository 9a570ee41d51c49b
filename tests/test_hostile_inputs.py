"""Hostile inputs to the features added since the first hostile suite.

Sensors, task-space references and paths, the any-arm scenario (``--robot``,
``--rigid``, torque limits), user builders, memory limits of runs and sensor delay
lines (both backends), and ``flexjoint plot`` of a run whose tool frame was added.
Each case asserts the error type and that the message names the bad value.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hostile_fixtures import ARM_URDF, check, two_link_urdf

import flexjoint as fj
from flexjoint.cli import main
from flexjoint.controllers.errors import TrajectoryError
from flexjoint.exceptions import FlexJointError, SimulationError
from flexjoint.model.errors import TorqueLimitError, UnknownNameError
from flexjoint.resources import MEMORY_LIMIT_ENV, check_memory, memory_limit, size_text
from flexjoint.scenarios import build
from flexjoint.scenarios.any_arm import arm_scenario, rigid_joints
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.sensors import Channel, Difference, Sensors
from flexjoint.sensors.errors import SensorError
from flexjoint.taskspace import CirclePath, LinePath, task_space_reference

BACKENDS = ["python", "native"] if fj.native.available() else ["python"]


def cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert "Traceback" not in out.err + out.out and "internal error" not in out.err, out.err
    return code, out.out, out.err


# ------------------------------------------------------------ sensors
@pytest.mark.parametrize(
    ("make", "parts"),
    [
        (lambda: Sensors(qq=Channel()), ["'qq'", "Sensors()", "'dq'"]),
        (lambda: Sensors(Channel(), Channel(), *[Channel()] * 7, 1), ["10 positional"]),
        (lambda: Channel(nois=0.1), ["'nois'", "'noise'"]),
        (lambda: Difference(cut_off=5.0), ["'cut_off'", "'cutoff'"]),
        (lambda: Channel(delay=2.5), ["2.5", "whole number"]),
        (lambda: Channel(delay=-1), ["-1", ">= 0"]),
        (lambda: Channel(delay="2"), ["'2'"]),
        (lambda: Channel(delay=True), ["True"]),
        (lambda: Channel(noise=-0.1), ["-0.1", "noise"]),
        (lambda: Channel(noise=float("nan")), ["nan"]),
        (lambda: Channel(noise=[]), ["empty"]),
        (lambda: Channel(noise="0.1"), ["'0.1'"]),
        (lambda: Channel(bias=float("inf")), ["inf"]),
        (lambda: Channel(counts=0), ["0", "counts"]),
        (lambda: Channel(counts=4096.0), ["4096.0", "whole number"]),
        (lambda: Channel(counts=4096, step=0.1), ["counts", "step"]),
        (lambda: Channel(gear_ratio=0), ["gear_ratio", "0"]),
        (lambda: Channel(bandwidth=0), ["bandwidth", "0"]),
        (lambda: Channel(bandwidth=-5.0), ["-5.0"]),
        (lambda: Difference(cutoff=float("nan")), ["nan"]),
        (lambda: Sensors(q=Difference()), ["sensors.q", "Channel"]),
        (lambda: Sensors(dq="ideal"), ["sensors.dq", "'ideal'"]),
        (lambda: Sensors(seed=-1), ["-1", "seed"]),
        (lambda: Sensors(seed=2**64), [str(2**64)]),
        (lambda: Sensors(seed=1.5), ["1.5"]),
    ],
    ids=lambda v: None,
)
def test_bad_sensor_settings(make, parts):
    check(make, SensorError, *parts)


@pytest.mark.parametrize("kind", [np.int64, np.int32, np.uint16])
def test_numpy_integers_are_whole_numbers(kind):
    c = Channel(delay=kind(2), counts=kind(4096))
    assert c.delay == 2 and type(c.delay) is int and c.counts == 4096 and type(c.counts) is int


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_huge_sensor_delay_is_refused_up_front(backend):
    b = build("iris-known", 0.01, backend=backend)
    sensors = Sensors(q=Channel(delay=10**9))
    err = check(
        lambda: b.simulate(sensors=sensors, progress=False), SensorError, "1000000000 ticks"
    )
    assert "memory limit" in str(err) and "GiB" in str(err)


# ------------------------------------------------------------ memory limits
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_run_too_long_for_memory_is_refused_with_its_size(capsys, backend):
    code, _, err = cli(
        capsys, "simulate", "--scenario", "iris-known", "--duration", "1e7", "--backend", backend
    )
    assert code == 2 and "10000000001 ticks" in err and "TiB" in err and "memory limit" in err
    assert "1e+07 s" in err


def test_the_memory_limit_can_be_lowered_and_raised(monkeypatch):
    b = build("iris-known", 2.0, backend="python")
    monkeypatch.setenv(MEMORY_LIMIT_ENV, "64K")
    err = check(lambda: b.simulate(progress=False), SimulationError, "64 KiB", MEMORY_LIMIT_ENV)
    assert "2001 ticks" in str(err)
    monkeypatch.setenv(MEMORY_LIMIT_ENV, "1G")
    assert memory_limit()[0] == 2**30


@pytest.mark.parametrize("text", ["lots", "-5G", "0", "1.5X", "G"])
def test_a_bad_memory_limit(monkeypatch, text):
    monkeypatch.setenv(MEMORY_LIMIT_ENV, text)
    check(memory_limit, FlexJointError, repr(text), MEMORY_LIMIT_ENV)


def test_memory_check_and_sizes():
    assert size_text(3 * 2**40) == "3 TiB" and size_text(512) == "512 B"
    assert size_text(1.5 * 2**20) == "1.5 MiB"
    check(lambda: check_memory(2.0**70, "x", "fix it", SimulationError), SimulationError, "fix it")
    check_memory(1024, "x", "fix it", SimulationError)  # 1 KiB: fine


# ------------------------------------------------------------ task space
@pytest.fixture(scope="module")
def table_arm(tmp_path_factory):
    """The planar two-link arm's tool on a wall (a Plane) through its start."""
    path = tmp_path_factory.mktemp("arm") / "arm.urdf"
    path.write_text(ARM_URDF)
    robot = fj.load_urdf(path, default_drives=True)
    q = np.array([0.3, 0.6])
    x = fj.scenarios.frame_position(robot, "tool", q)
    system = fj.ConstrainedRobot(robot, fj.Plane("tool", x, (1.0, 0.0, 0.0)), q_ref=q)
    return system, x, q


@pytest.mark.parametrize(
    "force",
    [-10.0, [-1.0], lambda t: -1.0 if t > 0.5 else 1.0, fj.taskspace.ForceProfile.ramp(0, -5, 1)],
    ids=["constant", "vector", "function", "ramp"],
)
def test_a_table_cannot_pull(table_arm, force):
    system, x, q = table_arm
    path = LinePath(x, x + [0.0, 0.01, 0.0], duration=1.0)
    err = check(
        lambda: task_space_reference(system, path, force, q_start=q, rate=20.0),
        TrajectoryError,
        "cannot pull",
        ">= 0",
    )
    assert "-" in str(err).split("at t")[0]


def test_a_table_pushing_is_accepted(table_arm):
    system, x, q = table_arm
    path = LinePath(x, x + [0.0, 0.01, 0.0], duration=1.0)
    ref = task_space_reference(system, path, 5.0, q_start=q, rate=20.0, orientation="free")
    assert np.allclose(ref.force_profile(0.3), [5.0])


@pytest.mark.parametrize(
    ("make", "parts"),
    [
        (lambda: LinePath([0.1, 0.2, 0.3], [0.1, 0.2, 0.3], duration=1.0), ["[0.1, 0.2, 0.3]"]),
        (lambda: LinePath([0, 0, 0], [0, 0, 0], speed=0.1), ["[0.0, 0.0, 0.0]", "length 0"]),
        (lambda: LinePath([0, 0], [1, 0, 0], duration=1.0), ["[0, 0]", "3 finite numbers"]),
        (lambda: LinePath([0, 0, "x"], [1, 0, 0], duration=1.0), ["'x'"]),
        (lambda: LinePath([0, 0, np.nan], [1, 0, 0], duration=1.0), ["nan"]),
        (lambda: LinePath([0, 0, 0], [1, 0, 0], duration=-1.0), ["-1"]),
        (lambda: CirclePath([0, 0, 0], -0.1, duration=1.0), ["-0.1"]),
        (lambda: CirclePath([0, 0, 0], 0.1, duration=0.0), ["0"]),
    ],
    ids=["same-point", "same-point-speed", "2d", "text", "nan", "negative-time", "radius", "t0"],
)
def test_bad_paths(make, parts):
    check(make, TrajectoryError, *parts)


# ------------------------------------------------------------ any arm, --rigid
@pytest.fixture(scope="module")
def ur5():
    return fj.load_example_robot("ur5")


@pytest.mark.parametrize(
    ("rigid", "parts"),
    [
        (",", ["','", "empty name"]),
        ("elbow_joint,,wrist_1_joint", ["empty name", "elbow_joint,,wrist_1_joint"]),
        ("elbow_joint,", ["empty name"]),
        ("elbow", ["'elbow'", "elbow_joint"]),
        ("elbow_joint,elbow_joint", ["twice"]),
    ],
    ids=["comma", "double-comma", "trailing", "unknown", "twice"],
)
def test_bad_rigid_lists(ur5, rigid, parts):
    check(lambda: rigid_joints(ur5, rigid), UnknownNameError, *parts)


def test_no_rigid_joint_is_fine(ur5):
    assert rigid_joints(ur5, "") == () and rigid_joints(ur5, "  ") == ()


def test_every_joint_rigid_runs(tmp_path, capsys):
    urdf = tmp_path / "two.urdf"
    urdf.write_text(two_link_urdf())
    code, out, err = cli(
        capsys, "simulate", "--robot", urdf, "--rigid", "j1,j2", "--duration", "0.05"
    )
    assert code == 0, err
    assert "rigid joints: j1, j2" in out and "K_tD none (no flexible joint)" in out


def test_a_torque_limit_below_gravity_is_named_before_gain_design(ur5):
    robot = ur5.with_torque_limits(0.5)
    err = check(lambda: arm_scenario(robot, duration=0.1), TorqueLimitError, "0.5 N m")
    assert "design_gains" not in str(err) and "shoulder_lift_joint" in str(err)


@pytest.mark.parametrize(
    ("options", "parts"),
    [
        ({"force": -10}, ["-10", ">= 0"]),
        ({"force": "lots"}, ["'lots'"]),
        ({"force": float("nan")}, ["nan"]),
        ({"surface": "ceiling"}, ["'ceiling'", "plane"]),
        ({"duration": 0}, ["0", "duration"]),
        ({"duration": float("inf")}, ["inf"]),
        ({"tool": "no_such_frame"}, ["'no_such_frame'"]),
    ],
    ids=["negative-force", "text-force", "nan-force", "surface", "zero-duration", "inf", "tool"],
)
def test_bad_arm_options(ur5, options, parts):
    check(lambda: arm_scenario(ur5, **options), FlexJointError, *parts)


# ------------------------------------------------------------ user builders
def test_a_builder_returning_three_values():
    from flexjoint.sweeps.execute import scenario_of

    s = scenario_of("sweep_builders:three_values", 0.1)
    check(lambda: s.build(0.1), ScenarioError, "3 values", "(plant, controller, x0, metadata)")


@pytest.mark.parametrize(
    ("result", "part"),
    [(None, "None"), ((1, 2, 3, {}), "int as its plant"), ("abcd", "'abcd'")],
    ids=["none", "not-a-plant", "text"],
)
def test_a_builder_returning_something_else(result, part):
    from flexjoint.scenarios import Scenario

    s = Scenario("mine", "a user builder", 1.0, "", lambda **o: result)
    check(lambda: s.build(0.1), ScenarioError, "'mine'", part)


# ------------------------------------------------------------ plot of an added tool frame
def test_plot_keeps_the_tool_path_of_an_added_tool_frame(tmp_path, capsys):
    urdf = tmp_path / "two.urdf"
    urdf.write_text(two_link_urdf())
    run = tmp_path / "run.npz"
    code, _, err = cli(capsys, "simulate", "--robot", urdf, "--duration", "0.05", "--out", run)
    assert code == 0, err
    log = fj.RunLog.load(run)
    assert log.metadata["added_frames"], "the scenario added a tool frame"
    from flexjoint.analysis.plots import _tool_paths

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p, p_d = _tool_paths(log, None)  # what plot_runs draws (it warned "no tool path")
    assert np.all(np.isfinite(p)) and np.allclose(p[0], p_d[0], atol=1e-6)


# ------------------------------------------------------------ friction and torque limits
@pytest.mark.parametrize(
    ("make", "parts"),
    [
        (lambda: fj.model.Friction(coulomb=-1.0), ["coulomb", "-1.0"]),
        (lambda: fj.model.Friction(coulomb="1"), ["coulomb", "'1'"]),
        (lambda: fj.model.Friction(coulomb=float("nan")), ["coulomb", "nan"]),
        (lambda: fj.model.Friction(coulomb=2.0, static=1.0), ["1.0", "2.0", "F_s"]),
        (lambda: fj.model.Friction(stribeck_velocity=0.0), ["stribeck_velocity", "0.0"]),
        (lambda: fj.model.Friction(width=-0.1), ["width", "-0.1"]),
        (lambda: fj.model.Friction(width=float("inf")), ["width", "inf"]),
        (lambda: fj.model.Friction.from_dict({"colomb": 1.0}), ["'colomb'", "coulomb"]),
        (lambda: fj.model.Friction.from_dict([1.0]), ["[1.0]", "table"]),
    ],
    ids=["negative", "text", "nan", "static-below", "v_s", "width", "width-inf", "key", "list"],
)
def test_bad_friction(make, parts):
    check(make, fj.DriveError, *parts)


@pytest.mark.parametrize(
    ("limits", "parts"),
    [
        ("effort", ["'effort'", "urdf"]),
        ({"no_joint": 5.0}, ["'no_joint'"]),
        ({"elbow_joint": -5.0}, ["-5.0", "elbow_joint"]),
        ([1.0, 2.0], ["2", "6"]),
        (-1.0, ["-1.0"]),
        (float("nan"), ["nan"]),
    ],
    ids=["text", "unknown-joint", "negative-joint", "short-list", "negative", "nan"],
)
def test_bad_torque_limits(ur5, limits, parts):
    check(lambda: ur5.with_torque_limits(limits), fj.DriveError, *parts)


@pytest.mark.parametrize(
    ("table", "parts"),
    [
        ("[joints.j1]\ntorque_limit = -3.0\n", ["j1", "-3.0"]),
        ("[joints.j1]\nstiffness = 100.0\ninertia = 0.1\ndamping = 0.1\nfriction = 3\n", ["j1"]),
        ("[joints.j1.friction]\ncoulomb = -1.0\n", ["j1", "coulomb", "-1.0"]),
        ("[joints.j1]\nrigid = true\nstiffness = 100.0\n", ["j1", "rigid", "stiffness"]),
        ("[joints.j9]\nstiffness = 100.0\n", ["j9"]),
    ],
    ids=["negative-limit", "friction-number", "friction-negative", "rigid-and-spring", "no-joint"],
)
def test_bad_drive_tables(tmp_path, table, parts):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(two_link_urdf())
    sidecar = tmp_path / "arm.drives.toml"
    head = "".join(
        f"[joints.{j}]\ninertia = 0.1\ndamping = 0.1\nstiffness = 100.0\n" for j in ("j1", "j2")
    )
    sidecar.write_text(_merge(head, table))  # good tables, the one under test merged in
    with pytest.raises(FlexJointError) as info:
        fj.load_urdf(urdf)
    for part in parts:
        assert part in str(info.value), (part, str(info.value))
    assert str(sidecar.name) in str(info.value) or "drives" in str(info.value)


def _merge(head: str, table: str) -> str:
    """``head``'s tables with ``table``'s keys replacing or added to the ones it names."""
    import tomllib

    data = tomllib.loads(head)
    extra = tomllib.loads(table)
    for joint, entry in extra.get("joints", {}).items():
        data["joints"].setdefault(joint, {}).update(entry)
    lines = []
    for joint, entry in data["joints"].items():
        lines.append(f"[joints.{joint}]")
        sub = {k: v for k, v in entry.items() if isinstance(v, dict)}
        for k, v in entry.items():
            if not isinstance(v, dict):
                lines.append(f"{k} = {str(v).lower() if isinstance(v, bool) else v}")
        for k, v in sub.items():
            lines.append(f"[joints.{joint}.{k}]")
            lines += [f"{kk} = {vv}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"
