"""The postures an any-arm run may start from, inside the joint limits.

:func:`postures`: the neutral configuration (clipped into the limits) and a fixed list of
bent postures (:data:`POSTURES`); when none of those keeps the links off the table
(:func:`~.arm_start.starts`): :func:`aimed_postures`, the tool pointing straight down
at points in front of the base (inverse kinematics, :mod:`flexjoint.taskspace.ik`), then
:func:`sampled_postures`, configurations drawn with a fixed seed.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.scenarios.link_geometry import link_centre

#: Bent postures tried after the neutral one: (name, amplitude [rad], sign of joint i is
#: ``(-1)**(i // period)``) applied from the middle of each joint's range.
POSTURES: tuple[tuple[str, float, int], ...] = (
    ("bent 0.5 rad, alternating", 0.5, 1),
    ("bent 1.0 rad, alternating", 1.0, 1),
    ("bent 0.5 rad, in pairs", 0.5, 2),
    ("bent 1.0 rad, in pairs", 1.0, 2),
    ("bent -0.5 rad, alternating", -0.5, 1),
    ("bent -1.0 rad, alternating", -1.0, 1),
    ("bent 1.5 rad, alternating", 1.5, 1),
    ("bent -1.5 rad, alternating", -1.5, 1),
)
#: Configurations sampled (a fixed seed) when no named posture keeps the links off the table.
SAMPLED = 48
#: Configurations drawn to pick the sampled ones from (those where the tool points down first).
DRAWS = 2000
#: Targets of :func:`aimed_postures`: (distance in front of the base, height above the base's
#: first joint), each a fraction of the arm's reach [-], in the order they are tried.
AIMS: tuple[tuple[float, float], ...] = (
    (0.4, -0.1),
    (0.5, -0.1),
    (0.3, -0.1),
    (0.4, 0.1),
    (0.5, 0.1),
    (0.4, -0.3),
    (0.3, 0.1),
    (0.5, -0.3),
)
#: Largest error of an aimed posture's tool: position [m] and orientation [rad], max norm.
AIM_ERROR = 1e-3


def joint_limits(robot: FlexibleJointRobot) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper position limits (n,) [rad or m]; -inf, inf for a joint without one.

    A URDF joint without a ``<limit>`` (or with lower = upper, as in some example-robot-data
    files) has none; Pinocchio stores 0, 0 for it.
    """
    lo = np.array(robot.model.lowerPositionLimit, dtype=float)
    hi = np.array(robot.model.upperPositionLimit, dtype=float)
    none = (np.abs(lo) > 1e300) | (np.abs(hi) > 1e300) | ~np.isfinite(lo + hi) | (hi <= lo)
    lo[none], hi[none] = -np.inf, np.inf
    return lo, hi


def joint_ranges(robot: FlexibleJointRobot, margin: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds (n,) a start keeps to: the limits less ``margin`` of the range.

    Joints without a limit (:func:`joint_limits`; continuous ones) get +-pi around 0.
    """
    lo, hi = joint_limits(robot)
    free = ~np.isfinite(lo)
    lo[free], hi[free] = -np.pi, np.pi
    pad = margin * (hi - lo)
    return lo + pad, hi - pad


def postures(robot: FlexibleJointRobot) -> list[tuple[str, np.ndarray]]:
    """The neutral configuration and the bent :data:`POSTURES`, each inside the ranges."""
    lo, hi = joint_ranges(robot)
    neutral = np.clip(robot.neutral(), lo, hi)
    mid = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
    mid = np.where((lo <= 0.0) & (hi >= 0.0), neutral, mid)  # bend from neutral where inside
    clipped = not np.array_equal(neutral, robot.neutral())
    out = [("neutral, clipped into the limits" if clipped else "neutral", neutral)]
    i = np.arange(robot.n)
    for name, amp, period in POSTURES:
        out.append((name, np.clip(mid + amp * (-1.0) ** (i // period), lo, hi)))
    return out


def pointing(robot: FlexibleJointRobot, tool: str) -> np.ndarray | None:
    """Where ``tool`` points (3,) in its joint's frame [m]: from the joint's origin to it.

    A tool at its joint's origin (less than 1 mm from it) points from the middle of its
    link's geometry (:func:`~.link_geometry.link_centre`), else its centre of mass, to it.
    None when the tool sits there too.
    """
    model = robot.model
    fid = robot.frame_id(tool)
    joint = model.frames[fid].parentJoint
    offset = np.array(model.frames[fid].placement.translation)
    if np.linalg.norm(offset) > 1e-3:
        return offset
    centre = link_centre(robot, joint)
    if centre is None:
        centre = np.array(model.inertias[joint].lever)
    offset = np.array(model.frames[fid].placement.translation) - centre
    return offset if np.linalg.norm(offset) > 1e-3 else None


def reach(robot: FlexibleJointRobot, tool: str) -> float:
    """Longest distance [m] from the first joint to ``tool``: the sum of the links' lengths."""
    model = robot.model
    fid = robot.frame_id(tool)
    lengths = [np.linalg.norm(M.translation) for M in list(model.jointPlacements)[2:]]
    return float(sum(lengths) + np.linalg.norm(model.frames[fid].placement.translation))


def aimed_postures(robot: FlexibleJointRobot, tool: str) -> Iterator[tuple[str, np.ndarray]]:
    """Configurations with ``tool`` pointing straight down at points in front of the base.

    The targets (:data:`AIMS`) lie on the horizontal line from the first joint's axis
    through the tool at the neutral configuration (world +x if the tool is on the axis);
    the tool's orientation there is the neutral one turned so that it points down
    (:func:`pointing`). Each target is solved by pink's differential IK inside the
    :func:`joint_ranges` (:meth:`flexjoint.taskspace.ik.FrameIK.coarse`), from the
    neutral configuration, else from each bent posture of :func:`postures` in turn,
    until the tool is within :data:`AIM_ERROR` of it; a solution that differs from those
    yielded before is yielded, named by where the tool is (its horizontal distance from
    the first joint's axis and its height z in the world frame [m]). Made one at a time (the
    caller stops at the first it takes). Yields nothing for an arm whose configuration
    is not a vector of angles (continuous joints) or whose tool points nowhere.
    """
    from flexjoint.taskspace.ik import FrameIK, IKOptions

    model = robot.model
    offset = pointing(robot, tool)
    if offset is None or model.nq != model.nv:
        return
    lo, hi = joint_ranges(robot)
    ranged = pin.Model(model)  # a copy: the IK keeps to the ranges, the robot's model untouched
    ranged.lowerPositionLimit, ranged.upperPositionLimit = lo, hi
    data = ranged.createData()
    fid = robot.frame_id(tool)
    seeds = [q for _, q in postures(robot)]
    pin.framesForwardKinematics(ranged, data, seeds[0])
    base = np.array(data.oMi[1].translation)
    front = np.array(data.oMf[fid].translation) - base
    front[2] = 0.0
    front = front / np.linalg.norm(front) if np.linalg.norm(front) > 1e-6 else np.eye(3)[0]
    d = np.array(data.oMi[model.frames[fid].parentJoint].rotation) @ offset
    turn = pin.Quaternion.FromTwoVectors(d / np.linalg.norm(d), np.array([0.0, 0.0, -1.0]))
    R = turn.matrix() @ np.array(data.oMf[fid].rotation)
    length = reach(robot, tool)
    ik = FrameIK(ranged, fid, True, seeds[0], IKOptions(coarse_tol=0.1 * AIM_ERROR))
    kept: list[np.ndarray] = []
    for ahead, up in AIMS:
        target = base + ahead * length * front + np.array([0.0, 0.0, up * length])
        for seed in seeds:
            q = ik.coarse(seed.copy(), target, R)
            if np.max(np.abs(ik.error(q, target, R))) < AIM_ERROR:
                break
        else:
            continue  # out of reach with the tool down, or in a corner of the ranges
        if np.any(q < lo) or np.any(q > hi) or any(np.max(np.abs(q - k)) < 1e-3 for k in kept):
            continue
        kept.append(q)
        pin.framesForwardKinematics(ranged, data, q)
        p = np.array(data.oMf[fid].translation)
        ahead = float(np.linalg.norm(p[:2] - base[:2]))
        yield f"tool down, {ahead:.2f} m in front of the base, z {p[2]:.2f} m", q


def sampled_postures(
    robot: FlexibleJointRobot, tool: str | None = None, count: int = SAMPLED
) -> list[tuple[str, Any]]:
    """``count`` configurations inside the ranges, drawn with a fixed seed (the same every time).

    With ``tool``: drawn from :data:`DRAWS` configurations, those where the tool points down
    (the direction from the middle of its link's geometry, or its centre of mass, to the
    tool frame within 60 deg of world -z) come first, so that the links stay above a
    table under the tool.
    """
    lo, hi = joint_ranges(robot)
    rng = np.random.default_rng(19)
    draws = rng.uniform(lo, hi, (DRAWS if tool is not None else count, robot.n))
    if tool is not None:
        model, data = robot.model, robot.model.createData()
        fid = robot.frame_id(tool)
        joint = model.frames[fid].parentJoint
        down = np.zeros(len(draws), dtype=bool)
        centre = link_centre(robot, joint)  # the tool points from its link's middle to it
        if centre is None:
            centre = np.array(model.inertias[joint].lever)
        offset = np.array(model.frames[fid].placement.translation) - centre
        if np.linalg.norm(offset) > 1e-3:
            for k, q in enumerate(draws):
                pin.forwardKinematics(model, data, q)
                d = np.array(data.oMi[joint].rotation) @ offset
                down[k] = d[2] < -0.5 * np.linalg.norm(d)
        draws = np.concatenate([draws[down], draws[~down]])[:count]
    return [(f"sampled #{k + 1}", q) for k, q in enumerate(draws)]


__all__ = [
    "AIMS",
    "AIM_ERROR",
    "POSTURES",
    "DRAWS",
    "SAMPLED",
    "aimed_postures",
    "joint_limits",
    "joint_ranges",
    "pointing",
    "postures",
    "reach",
    "sampled_postures",
]
