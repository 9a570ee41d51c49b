"""The postures an any-arm run may start from, inside the joint limits.

:func:`postures`: the neutral configuration (clipped into the limits) and a fixed list of
bent postures (:data:`POSTURES`); :func:`sampled_postures`: configurations drawn with a
fixed seed, tried when none of those keeps the links off the table
(:func:`~.arm_start.starts`).
"""

from __future__ import annotations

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
    "POSTURES",
    "DRAWS",
    "SAMPLED",
    "joint_limits",
    "joint_ranges",
    "postures",
    "sampled_postures",
]
