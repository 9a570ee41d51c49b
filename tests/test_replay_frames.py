"""Frames added in code (``robot.model.addFrame``) are recorded in the run log and replayed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint.cli import main
from flexjoint.exceptions import RobotModelError
from flexjoint.model.sources import add_frames, added_frames
from flexjoint.viewer import viewer_for_log

pytest.importorskip("meshcat")

Q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
TIP = np.array([0.01, -0.02, 0.15])  # a contact point 15 cm past the wrist, off its axis


def ur5_with_tip() -> fj.FlexibleJointRobot:
    robot = fj.load_example_robot("ur5")
    joint = robot.model.getJointId("wrist_3_joint")
    R = pin.utils.rotate("x", 0.3)
    robot.model.addFrame(pin.Frame("tip", joint, 0, pin.SE3(R, TIP), pin.FrameType.OP_FRAME))
    return robot


@pytest.fixture(scope="module")
def tip_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real run of UR5 pressing its added frame on a table, saved to disk."""
    robot = ur5_with_tip()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, Q0)
    point = data.oMf[robot.frame_id("tip")].translation.copy()
    system = fj.ConstrainedRobot(robot, fj.Plane("tip", point, (0, 0, 1)), q_ref=Q0)
    plant = fj.Plant(system)
    hold = fj.ConstantTorque(robot.gravity(Q0), kappa=1)
    log = fj.simulate(plant, hold, plant.state(Q0), 0.1)
    assert log.status == "completed"
    return log.save(tmp_path_factory.mktemp("tip") / "tip.npz")


def test_the_log_records_only_the_added_frame(tip_run: Path) -> None:
    records = fj.RunLog.load(tip_run).metadata["added_frames"]
    assert [r["name"] for r in records] == ["tip"]
    (tip,) = records
    assert tip["parent_joint"] == "wrist_3_joint" and tip["type"] == "OP_FRAME"
    M = np.array(tip["placement"])
    assert np.allclose(M[:3, 3], TIP) and np.allclose(M[:3, :3], pin.utils.rotate("x", 0.3))
    plain = fj.load_example_robot("panda")
    assert added_frames(plain.model, plain.source) == []


def test_replay_re_adds_the_frame(tip_run: Path) -> None:
    log = fj.RunLog.load(tip_run)
    viewer = viewer_for_log(log, server=False, detail="low")
    assert viewer.path_frames == ["tip"]
    # the re-added frame is the one the run used: its point stays on the run's table
    plane = log.metadata["constraints"][0]
    X = viewer.points(log.q[0])[0]
    assert abs(np.asarray(plane["normal"]) @ (X - np.asarray(plane["point"]))) < 1e-6
    expected = ur5_with_tip()
    data = expected.model.createData()
    pin.framesForwardKinematics(expected.model, data, log.q[-1])
    assert np.allclose(viewer.points(log.q[-1])[0], data.oMf[expected.frame_id("tip")].translation)


def test_flexjoint_replay_of_a_log_with_an_added_frame(tip_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "tip.html"
    assert main(["replay", str(tip_run), "--html", str(out), "--detail", "low"]) == 0
    assert out.stat().st_size > 100_000 and "new MeshCat.Viewer" in out.read_text()


def test_add_frames_refuses_damaged_records() -> None:
    model = fj.load_example_robot("ur5").model
    record = {"name": "tip", "parent_joint": "no_such_joint", "placement": np.eye(4).tolist()}
    with pytest.raises(RobotModelError, match="'no_such_joint', which this robot does not have"):
        add_frames(model, [record])
    with pytest.raises(RobotModelError, match="is damaged"):
        add_frames(model, [{"name": "tip", "parent_joint": "wrist_3_joint", "placement": [1, 2]}])
    good = {**record, "parent_joint": "wrist_3_joint", "type": "OP_FRAME"}
    assert add_frames(model, [good]) == 1
    assert add_frames(model, [good]) == 0  # already there


def test_replay_takes_the_robot_object(tip_run: Path, tmp_path: Path) -> None:
    log = fj.RunLog.load(tip_run)
    del log.metadata["added_frames"]  # as a log written before frames were recorded
    with pytest.raises(
        fj.viewer.ViewerError, match="frame 'tip' is not on the robot rebuilt .* pass robot="
    ):
        viewer_for_log(log, server=False, detail="low")
    from flexjoint.viewer import write_replay_html

    out = write_replay_html(log, tmp_path / "tip.html", detail="low", robot=ur5_with_tip())
    assert out.stat().st_size > 100_000
    viewer = viewer_for_log(log, server=False, detail="low", robot=ur5_with_tip())
    assert viewer.path_frames == ["tip"]
    with pytest.raises(fj.viewer.ViewerError, match="differ from the given robot's"):
        viewer_for_log(log, server=False, robot=fj.load_example_robot("panda"))
