"""The links' geometry against the table: clearance, and the flange of the last link.

A table under the tool is a box (:data:`TABLE_HALF_WIDTH` each way around the tool's
start, its top the constraint's plane, down to the floor ``z = 0``). Every link but the
tool's own (the geometry on the tool frame's joint) must stay clear of it at the start
and along the run: :func:`table_clearance` computes the smallest distance with
Pinocchio's geometry model and coal (the robot's collision geometry, else its visual
geometry; :func:`flexjoint.model.sources.build_visual_model`). :func:`flange` finds the end of
the last link's geometry along its joint's axis, where an automatic tool frame goes.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from flexjoint.exceptions import FlexJointError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.system.shapes import Plane

#: Half-width [m] of the table box around the tool's start (a square), and its thickness.
TABLE_HALF_WIDTH = 0.1
TABLE_THICKNESS = 0.02
#: Links closer than this [m] to the table count as touching it.
TOUCHING = 1e-3


@lru_cache(maxsize=64)
def _geometry(source: Any) -> pin.GeometryModel | None:
    from flexjoint.model.sources import build_visual_model

    for kind in ("collision", "visual"):
        try:
            geom = build_visual_model(source, kind=kind)
        except (FlexJointError, ValueError, RuntimeError, OSError):
            continue
        if len(geom.geometryObjects):
            return geom
    return None


def link_geometry(robot: FlexibleJointRobot) -> pin.GeometryModel | None:
    """The robot's collision geometry (else visual), or None if it has none or no source."""
    source = getattr(robot, "source", None)
    if source is None or getattr(source, "kind", "unknown") == "unknown":
        return None
    try:
        return _geometry(source)
    except TypeError:  # a source that cannot be hashed: build it each time
        return _geometry.__wrapped__(source)


def _corners(obj: pin.GeometryObject) -> np.ndarray:
    """The 8 corners (8, 3) of ``obj``'s bounding box in its parent joint's frame [m]."""
    g = obj.geometry
    g.computeLocalAABB()
    box = g.aabb_local
    lo, hi = np.array(box.min_), np.array(box.max_)
    c = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    M = obj.placement
    return c @ np.array(M.rotation).T + np.array(M.translation)


def flange(robot: FlexibleJointRobot, joint: int) -> tuple[np.ndarray, str] | None:
    """The flange of joint ``joint``'s link (3,) in the joint's frame [m], and how it was found.

    Along the joint's axis (toward the link's centre of mass) when the centre of mass lies
    more along the axis than across it (a wrist: the flange is the end of the link's
    geometry along the axis); else along the direction of the centre of mass (a link
    swinging about its joint: its far end). The point is the far end of the link's
    geometry (its bounding boxes) along that direction, on the line through the joint.
    None without geometry on that joint.
    """
    geom = link_geometry(robot)
    objs = [] if geom is None else [o for o in geom.geometryObjects if o.parentJoint == joint]
    if not objs:
        return None
    jm = robot.model.joints[joint]
    kind = jm.shortname()
    try:
        axis = np.asarray(jm.extract().axis, dtype=float)
    except AttributeError:
        axis = np.eye(3)["XYZ".index(kind[-1])] if kind[-1] in "XYZ" else np.zeros(3)
    com = np.array(robot.model.inertias[joint].lever)
    along = float(com @ axis)
    across = com - along * axis
    if np.linalg.norm(axis) > 0 and abs(along) >= np.linalg.norm(across):
        d, how = (axis if along >= 0 else -axis), "along the last joint's axis"
    elif np.linalg.norm(across) > 0:
        d, how = across / np.linalg.norm(across), "toward the last link's centre of mass"
    else:
        return None
    reach = max(float(np.max(_corners(o) @ d)) for o in objs)
    return (reach * d, how) if reach > 0 else None


def link_centre(robot: FlexibleJointRobot, joint: int) -> np.ndarray | None:
    """The middle (3,) of joint ``joint``'s link geometry (its bounding boxes) in its frame [m]."""
    geom = link_geometry(robot)
    objs = [] if geom is None else [o for o in geom.geometryObjects if o.parentJoint == joint]
    if not objs:
        return None
    corners = np.concatenate([_corners(o) for o in objs])
    return 0.5 * (corners.min(axis=0) + corners.max(axis=0))


def table_box(point: np.ndarray, normal: np.ndarray) -> tuple[coal.Box, pin.SE3]:
    """The table under the tool: a box whose top face is the plane through ``point``.

    A table (normal up) reaches down to the floor (z = 0, the robot's base), at least
    :data:`TABLE_THICKNESS`: a link under the table top is inside the table.
    """
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    z = np.array([0.0, 0.0, 1.0])
    R = pin.Quaternion.FromTwoVectors(z, n).matrix()
    height = float(point[2]) if n[2] > 0.5 else 0.0
    thick = max(TABLE_THICKNESS, height)
    centre = np.asarray(point, dtype=float) - 0.5 * thick * n
    box = coal.Box(2 * TABLE_HALF_WIDTH, 2 * TABLE_HALF_WIDTH, thick)
    return box, pin.SE3(R, centre)


def table_clearance(
    robot: FlexibleJointRobot, tool_joint: int, point: Any, normal: Any, Q: Any
) -> tuple[float, str] | None:
    """Smallest distance [m] from a link (not the tool's) to the table box over ``Q``, and which.

    ``Q``: configurations (N, n) [rad]; ``point``, ``normal``: the table's plane (world).
    Negative: the link crosses the table. None: the robot has no geometry to check.
    """
    geom = link_geometry(robot)
    if geom is None:
        return None
    model = robot.model
    data = model.createData()
    box, placement = table_box(np.asarray(point), np.asarray(normal))
    table = coal.CollisionObject(box, coal.Transform3s(placement.rotation, placement.translation))
    gdata = pin.GeometryData(geom)
    links = [i for i, o in enumerate(geom.geometryObjects) if o.parentJoint != tool_joint]
    best, name = np.inf, ""
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    for q in np.atleast_2d(np.asarray(Q, dtype=float)):
        pin.updateGeometryPlacements(model, data, geom, gdata, q)
        for i in links:
            obj = geom.geometryObjects[i]
            M = gdata.oMg[i]
            other = coal.CollisionObject(obj.geometry, coal.Transform3s(M.rotation, M.translation))
            result.clear()
            d = coal.distance(other, table, request, result)
            if d < best:
                best, name = float(d), str(obj.name)
    return best, name


def run_clearance(
    arm: FlexibleJointRobot, tool: str, system: Any, ref: Any, T: float
) -> dict[str, Any]:
    """The closest link but the tool's to a plane's table over the run: ``distance``, ``link``.

    ``ref``'s configurations at :data:`~.arm_start.PATH_SAMPLES` times over ``T`` [s];
    both None on another surface or without geometry.
    """
    surface = system.constraints[0]
    if not isinstance(surface, Plane):
        return {"distance": None, "link": None}
    joint = arm.model.frames[arm.frame_id(tool)].parentJoint
    Q = ref.full_configurations(np.linspace(0.0, T, 11))
    ref.reset()
    found = table_clearance(arm, joint, surface.point, surface.normal, Q)
    return (
        {"distance": None, "link": None}
        if found is None
        else dict(zip(("distance", "link"), found, strict=True))
    )


__all__ = [
    "TABLE_HALF_WIDTH",
    "TABLE_THICKNESS",
    "TOUCHING",
    "flange",
    "link_centre",
    "link_geometry",
    "run_clearance",
    "table_box",
    "table_clearance",
]
