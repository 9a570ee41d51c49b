"""The tool of an arm: the frame a surface constrains, chosen or checked.

:func:`pick_tool` names the constrained frame of an arm that has none given (a frame
beyond the last moving joint, where a tool would be; docs/arms.md); :func:`check_tool`
refuses a frame that does not exist (listing candidates) or does not move.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import RobotModelError
from flexjoint.model.errors import UnknownNameError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.scenarios.link_geometry import flange

#: Frame-name parts that mark a tool point, most telling first (case-insensitive).
TOOL_WORDS: tuple[str, ...] = ("tcp", "tool", "end_effector", "eef", "grasp", "contact", "tip")
#: A frame this close [m] to its joint's origin does not move with that joint's angle.
ON_AXIS = 1e-3
#: Name of the frame added at the last link's flange when no frame lies off the joint.
ADDED_TOOL = "arm_tool"


@dataclass(frozen=True)
class ToolChoice:
    """The constrained frame and why it was chosen.

    Attributes
    ----------
    frame
        A name :meth:`FlexibleJointRobot.frame_id` resolves (``"name:BODY"`` when a
        name is used by several frames).
    reason
        One line: how it was chosen (given, a tool-like name, the farthest frame, added).
    added
        The frame was added to the robot's model (at the last link's flange).
    """

    frame: str
    reason: str
    added: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.frame, str) or not self.frame:
            raise RobotModelError(f"ToolChoice.frame must be a frame name, got {self.frame!r}")
        object.__setattr__(self, "reason", str(self.reason))
        object.__setattr__(self, "added", bool(self.added))


def _frame_spec(model: pin.Model, fid: int) -> str:
    f = model.frames[fid]
    if sum(g.name == f.name for g in model.frames) == 1:
        return str(f.name)
    return f"{f.name}:{str(f.type).rsplit('.', 1)[-1]}"


def _distance(model: pin.Model, fid: int) -> float:
    return float(np.linalg.norm(model.frames[fid].placement.translation))


def tool_frames(model: pin.Model, joint: int) -> list[int]:
    """Frames a tool can be on joint ``joint``: attached beyond it by a fixed joint, or added.

    The BODY frames of links welded to the joint's link by fixed joints, and operational
    frames, in model order; not the joint's own link frame (it sits on the joint's origin).
    """
    out = []
    for i, f in enumerate(model.frames):
        if f.parentJoint != joint:
            continue
        parent = model.frames[f.parentFrame] if f.parentFrame < len(model.frames) else None
        welded = (
            f.type == pin.FrameType.BODY
            and parent is not None
            and (parent.type == pin.FrameType.FIXED_JOINT)
        )
        if welded or f.type == pin.FrameType.OP_FRAME:
            out.append(i)
    return out


def last_joint(model: pin.Model) -> int:
    """The moving joint deepest in the tree (the last of the chain; ties: the later index)."""
    if model.njoints < 2:
        raise RobotModelError("the robot has no moving joint: a tool needs a moving link")
    return max(range(1, model.njoints), key=lambda j: (len(model.supports[j]), j))


def pick_tool(robot: FlexibleJointRobot, tool: str | None = None) -> ToolChoice:
    """The constrained frame: ``tool`` if given (checked), else chosen beyond the last joint.

    The choice: among the frames beyond the last moving joint (:func:`last_joint`,
    :func:`tool_frames`), the first whose name contains a word of :data:`TOOL_WORDS` (in
    that order), else the farthest from the joint. If the last link has no such frame
    (only its own, on the joint's origin), an operational frame :data:`ADDED_TOOL` is
    added to ``robot.model`` at the last link's flange (:func:`~.link_geometry.flange`:
    the end of its geometry along the joint's axis; its centre of mass if it has no
    geometry), and the reason says where (the run log records it, so a replay re-adds it).

    Raises
    ------
    UnknownNameError, RobotModelError
        ``tool`` does not exist or does not move (:func:`check_tool`).
    """
    model = robot.model
    if tool is not None:
        check_tool(robot, tool)
        return ToolChoice(str(tool), f"{tool!r} (given)")
    j = last_joint(model)
    joint = model.names[j]
    beyond = tool_frames(model, j)
    for word in TOOL_WORDS:
        for i in beyond:
            if word in model.frames[i].name.lower():
                spec = _frame_spec(model, i)
                return ToolChoice(
                    spec, f"{spec!r}: beyond the last joint {joint!r}, named {word!r}"
                )
    if beyond:
        i = max(beyond, key=lambda i: (_distance(model, i), i))
        spec = _frame_spec(model, i)
        return ToolChoice(
            spec,
            f"{spec!r}: the frame beyond the last joint {joint!r} farthest from it "
            f"({_distance(model, i):.3g} m)",
        )
    found = flange(robot, j)
    com = np.array(model.inertias[j].lever)
    point = com if found is None else found[0]
    if np.linalg.norm(point) <= ON_AXIS:
        raise RobotModelError(
            f"no frame lies beyond the last joint {joint!r} and its link's centre of mass is on "
            "the joint: name a tool frame on a moving link (tool=...)"
        )
    parent = next((i for i, f in enumerate(model.frames) if f.parentJoint == j), 0)
    if not model.existFrame(ADDED_TOOL):
        model.addFrame(
            pin.Frame(ADDED_TOOL, j, parent, pin.SE3(np.eye(3), point), pin.FrameType.OP_FRAME)
        )
    where = (
        "at the centre of mass of the last link (it has no geometry to find its flange)"
        if found is None
        else f"at the flange of the last link (the end of its geometry {found[1]})"
    )
    return ToolChoice(
        ADDED_TOOL,
        f"{ADDED_TOOL!r}: added {where}, {np.round(point, 4).tolist()} m in joint {joint!r}; "
        "no frame lies beyond that joint",
        added=True,
    )


def check_tool(robot: FlexibleJointRobot, tool: str) -> int:
    """The index of frame ``tool``, or an error if it does not exist or does not move.

    Raises
    ------
    UnknownNameError
        No such frame; the message lists a few candidates (frames on the last joint).
    RobotModelError
        The frame is attached before the first moving joint (it never moves).
    """
    model = robot.model
    try:
        fid = robot.frame_id(tool)
    except UnknownNameError:
        raise UnknownNameError(
            f"tool frame {tool!r} does not exist; candidates: {candidates(robot)}"
        ) from None
    if model.frames[fid].parentJoint == 0:
        raise RobotModelError(
            f"tool frame {tool!r} does not move: it is attached before the first moving joint "
            f"(to the base); use a frame on a moving link, e.g. {candidates(robot)}"
        )
    return fid


def candidates(robot: FlexibleJointRobot, count: int = 5) -> list[str]:
    """Up to ``count`` frame names on the last moving joint (tool candidates)."""
    model = robot.model
    j = last_joint(model)
    names = [
        str(f.name)
        for f in model.frames
        if f.parentJoint == j and f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)
    ]
    return list(dict.fromkeys(reversed(names)))[:count]


__all__ = [
    "ADDED_TOOL",
    "ON_AXIS",
    "TOOL_WORDS",
    "ToolChoice",
    "candidates",
    "check_tool",
    "last_joint",
    "pick_tool",
    "tool_frames",
]
