"""A table that is a table (issue 19, item 5): flexjoint.scenarios.link_geometry and the starts.

On every arm of the arms table (docs/arms.md) and the two third-party-shaped URDFs: the
start of ``--surface plane`` puts the tool on a horizontal table (normal within 30 deg of
+z; a wall only for an arm that cannot move its tool vertically), and no link but the
tool's comes within 1 mm of the table at the start or along the run's reference. The
distances are computed here through Pinocchio's own collision pairs
(``pin.computeDistances``), not with the module's coal calls. The automatic tool frame
is at the flange of the last link: for the iiwa-like URDF, the top of link_7's mesh,
read from its STL file here.
"""

from __future__ import annotations

import struct
import warnings

import numpy as np
import pinocchio as pin
import pytest
from third_party import IIWA, XARM6

import flexjoint as fj
from flexjoint.benchmarking.arms import all_arms, label
from flexjoint.cli import main
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.model.sources import build_visual_model
from flexjoint.scenarios.any_arm import load_arm
from flexjoint.scenarios.arm_start import PATH_SAMPLES, starts
from flexjoint.scenarios.arm_tool import ADDED_TOOL, pick_tool
from flexjoint.scenarios.link_geometry import TOUCHING, table_box

ARMS = [*all_arms(), str(IIWA), str(XARM6)]
#: Arms no start of which keeps every link clear (docs/arms_loading.md, any arm): the
#: xArm6-shaped URDF (its link5 mesh reaches past its tool, below).
CROSSING = ("xarm6.urdf",)


def _load(arm: str) -> fj.FlexibleJointRobot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the third-party files' assumptions (said elsewhere)
        return load_arm(arm, repair_inertia=arm == str(XARM6))


def geometry(robot) -> pin.GeometryModel:
    """The links' collision geometry, else their visual geometry (the URDFs of urdf/)."""
    geom = build_visual_model(robot.source, kind="collision")
    return geom if len(geom.geometryObjects) else build_visual_model(robot.source, kind="visual")


def pinocchio_clearance(robot, tool_joint, point, normal, Q) -> float:
    """Smallest distance of a link but the tool's to the table box, by pin.computeDistances."""
    geom = geometry(robot)
    box, placement = table_box(point, normal)
    table = geom.addGeometryObject(pin.GeometryObject("table", 0, 0, placement, box))
    for i, obj in enumerate(geom.geometryObjects):
        if i != table and obj.parentJoint != tool_joint:
            geom.addCollisionPair(pin.CollisionPair(i, table))
    data, gdata = robot.model.createData(), pin.GeometryData(geom)
    best = np.inf
    for q in Q:
        pin.computeDistances(robot.model, data, geom, gdata, q)
        best = min(best, min(r.min_distance for r in gdata.distanceResults))
    return float(best)


#: The arms whose start search takes 10-20 CPU-s: in the slow tier (README, Tests).
SLOW_ARMS = ("so101", "ur3_gripper")


@pytest.mark.parametrize(
    "arm",
    [
        pytest.param(arm, id=label(arm), marks=[pytest.mark.slow] * (label(arm) in SLOW_ARMS))
        for arm in ARMS
    ],
)
def test_the_start_is_above_a_table_its_links_keep_clear_of(arm) -> None:
    robot = _load(arm)
    tool = pick_tool(robot).frame
    start, system, motion = next(iter(starts(robot, tool, "plane", 3.0)))
    (plane,) = system.constraints
    normal = np.asarray(plane.normal) / np.linalg.norm(plane.normal)
    data = robot.model.createData()
    fid = robot.frame_id(tool)
    pin.framesForwardKinematics(robot.model, data, start.q)
    assert np.allclose(data.oMf[fid].translation, plane.point)  # the tool on the table
    if normal[2] < np.cos(np.radians(30)):  # a wall: only where the tool cannot move up
        for q in np.random.default_rng(0).uniform(-1, 1, (4, robot.n)):
            pin.computeFrameJacobian(robot.model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
            J = pin.getFrameJacobian(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            assert np.linalg.norm(J[2, :]) < 1e-9
        assert abs(normal[2]) < 1e-9
        return
    reference = ConstrainedReference(system, motion, 0.0, q_guess=start.q)
    Q = reference.full_configurations(np.linspace(0.0, 3.0, PATH_SAMPLES))
    joint = robot.model.frames[fid].parentJoint
    assert robot.source is not None and len(geometry(robot).geometryObjects)
    clearance = pinocchio_clearance(robot, joint, plane.point, normal, Q)
    if label(arm) in CROSSING:  # the last resort, and its reason says so
        assert "a link other than the tool touches or crosses the table" in start.reason
        assert -0.02 < clearance < TOUCHING
        return
    assert clearance >= TOUCHING and "clear of the table" in start.reason


def test_the_xarm6_like_link5_reaches_past_its_tool() -> None:
    # why xarm6.urdf is the exception above: link5's mesh (tests/data/third_party) reaches
    # 22 mm beyond joint6's origin, where link_eef is, along joint6's axis
    robot = _load(str(XARM6))
    geom = geometry(robot)
    (link5,) = [o for o in geom.geometryObjects if o.parentJoint == 5]
    M6 = robot.model.jointPlacements[6]
    axis = np.array(M6.rotation)[:, 2]  # joint6 turns about its own z
    vertices = np.array(link5.geometry.vertices()) @ np.array(link5.placement.rotation).T
    beyond = float(np.max((vertices - np.array(M6.translation)) @ axis))
    assert robot.model.frames[robot.frame_id("link_eef")].placement.translation.tolist() == [
        0,
        0,
        0,
    ]
    assert beyond > 0.01


def _stl_vertices(path) -> np.ndarray:
    raw = path.read_bytes()
    if raw[:5] == b"solid" and b"facet" in raw[:400]:
        words = raw.decode().split()
        return np.array([[float(w) for w in words[i + 1 : i + 4]]
                         for i, w in enumerate(words) if w == "vertex"])  # fmt: skip
    (count,) = struct.unpack("<I", raw[80:84])
    rows = [struct.unpack("<12f", raw[84 + 50 * k : 84 + 50 * k + 48]) for k in range(count)]
    return np.array(rows)[:, 3:].reshape(-1, 3)


def test_the_added_tool_is_at_the_flange_and_the_cli_says_so(tmp_path, capsys) -> None:
    robot = _load(str(IIWA))
    choice = pick_tool(robot)
    assert choice.frame == ADDED_TOOL and choice.added
    frame = robot.model.frames[robot.frame_id(ADDED_TOOL)]
    top = _stl_vertices(IIWA.parent / "meshes" / "link_7.stl")[:, 2].max()  # axis z, origin 0
    assert np.allclose(frame.placement.translation, [0.0, 0.0, top], atol=1e-6)
    com = np.array(robot.model.inertias[frame.parentJoint].lever)
    assert not np.allclose(frame.placement.translation, com)  # not the centre of mass
    assert main(["simulate", "--robot", str(IIWA), "--duration", "0.2"]) in (0, 1)
    out = capsys.readouterr().out
    assert "added at the flange of the last link" in out and f"{top:.4g}" in out
    assert "closest link to the table over the run" in out
