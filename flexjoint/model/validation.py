"""Checks that refuse physically impossible or unsupported robot descriptions at load time.

:func:`check_urdf_tree` reads the URDF XML before Pinocchio does and names the
link or joint at fault: duplicate names, missing parent/child links, kinematic
loops (a link with two parents, or no root), mimic joints (not supported),
masses and inertias that no body can have (:mod:`flexjoint.model.inertia`: negative mass;
an inertia tensor that is not positive semi-definite or violates the triangle
inequality ``I_a + I_b >= I_c`` of its principal moments; every such violation of
every link in one error, or repaired on request), non-finite numbers and a zero
joint axis. A zero inertia tensor with a positive mass (a point mass) is accepted.

:func:`check_model` checks the Pinocchio model after joints are locked (at least
one moving joint; every body's inertia physical). :func:`pinocchio_stderr`
captures what Pinocchio prints on C++ ``stderr`` so that its reason reaches the
error message. :func:`resolve_frame` finds a frame by name, index or
``"name@parent_joint"`` / ``"name:TYPE"`` when a name is used twice.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import ConstraintError, RobotModelError
from flexjoint.model.errors import AmbiguousNameError, UnknownNameError
from flexjoint.model.inertia import InertiaRepair, check_inertias, inertia_problem

#: URDF joint types; the 1-dof ones flexjoint can drive are revolute and prismatic.
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def _numbers(text: str | None, count: int, what: str, where: str) -> list[float]:
    """``count`` finite numbers from an attribute's text, or a :class:`RobotModelError`."""
    parts = (text or "").split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise RobotModelError(
            f"{where}: {what} is {text!r}; it must be {count} finite number(s): fix the URDF"
        )
    return values


def _check_origin(parent: ET.Element, what: str, where: str) -> None:
    """The ``<origin xyz rpy>`` under ``parent`` (if any): three finite numbers each."""
    origin = parent.find("origin")
    if origin is not None:
        for attr in ("xyz", "rpy"):
            if origin.get(attr) is not None:
                _numbers(origin.get(attr), 3, f"{what} {attr}", where)


def _check_joint(
    joint: ET.Element, links: set[str], where: str, locked: Sequence[str]
) -> tuple[str, str, str]:
    """One joint's name, parent and child, checked; returns ``(name, parent, child)``."""
    name = joint.get("name")
    if not name:
        raise RobotModelError(f"{where}: a <joint> has no name attribute: name every joint")
    kind = joint.get("type")  # unknown types: Pinocchio's error, explained by yourdfpy
    if joint.find("mimic") is not None and name not in locked and kind != "fixed":
        other = joint.find("mimic").get("joint")  # type: ignore[union-attr]
        raise RobotModelError(
            f"{where}: joint {name!r} mimics joint {other!r}; flexjoint does not support mimic "
            "joints yet (each joint gets its own drive): lock it (load_urdf(locked_joints=[...]) "
            "or load_example_robot(lock=[...])) or remove the <mimic> element and give it a drive"
        )
    ends = []
    for end in ("parent", "child"):
        el = joint.find(end)
        link = el.get("link") if el is not None else None
        if not link:
            raise RobotModelError(f"{where}: joint {name!r} has no <{end} link=...>: add it")
        if link not in links:
            raise RobotModelError(
                f"{where}: joint {name!r} names {end} link {link!r}, which the URDF does not "
                "define: add the <link> or fix the name"
            )
        ends.append(link)
    if ends[0] == ends[1]:
        raise RobotModelError(f"{where}: joint {name!r} connects link {ends[0]!r} to itself")
    _check_origin(joint, f"joint {name!r} origin", where)
    axis = joint.find("axis")
    if axis is not None and kind in ("revolute", "continuous", "prismatic"):
        xyz = _numbers(axis.get("xyz", "1 0 0"), 3, f"joint {name!r} axis", where)
        if max(abs(a) for a in xyz) < 1e-12:
            raise RobotModelError(f"{where}: joint {name!r} has a zero axis {xyz}: fix the URDF")
    return name, ends[0], ends[1]


def check_urdf_tree(
    root: ET.Element, where: str, locked: Sequence[str] = (), repair_inertia: bool = False
) -> list[InertiaRepair]:
    """Refuse URDF content that no physical serial robot has, naming the link or joint.

    Parameters
    ----------
    root
        The parsed ``<robot>`` element.
    where
        How to name the source in messages (e.g. ``"URDF file 'arm.urdf'"``).
    locked
        Joints that will be locked (a locked mimic joint is accepted).
    repair_inertia
        Replace unphysical inertia tensors (in ``root``) by the nearest physical ones
        (:func:`~flexjoint.model.inertia.check_inertias`) instead of refusing them.

    Returns
    -------
    list of InertiaRepair
        The links whose inertia was repaired.

    Raises
    ------
    RobotModelError
        See the module docstring for what is checked; every physical violation of
        the masses and inertias in one error.
    """
    names = [link.get("name") for link in root.findall("link")]
    if any(not n for n in names):
        raise RobotModelError(f"{where}: a <link> has no name attribute: name every link")
    dup = sorted({n for n in names if names.count(n) > 1 and n})
    if dup:
        raise RobotModelError(f"{where}: link names {dup} are used twice; link names must differ")
    links = {str(n) for n in names}
    if not links:
        raise RobotModelError(f"{where}: the URDF has no <link>")
    parent_of: dict[str, str] = {}
    joint_names: list[str] = []
    children: dict[str, list[str]] = {}
    fixed: dict[str, list[str]] = {}  # the same, fixed joints only
    for joint in root.findall("joint"):
        name, parent, child = _check_joint(joint, links, where, locked)
        if name in joint_names:
            raise RobotModelError(f"{where}: joint name {name!r} is used twice; names must differ")
        joint_names.append(name)
        if child in parent_of:
            raise RobotModelError(
                f"{where}: kinematic loop: link {child!r} is the child of joints "
                f"{parent_of[child]!r} and {name!r}; a URDF is a tree (close loops with a "
                "constraint instead)"
            )
        parent_of[child] = name
        children.setdefault(parent, []).append(child)
        if joint.get("type") == "fixed":
            fixed.setdefault(parent, []).append(child)
    roots = sorted(links - set(parent_of))
    if not roots:
        raise RobotModelError(
            f"{where}: kinematic loop: every link has a parent joint, so the chain has no root"
        )
    if len(roots) > 1:
        raise RobotModelError(
            f"{where}: links {roots} are not connected to each other; a URDF has one root link: "
            "join them with joints"
        )
    seen, todo = set(), [roots[0]]
    while todo:
        link = todo.pop()
        seen.add(link)
        todo.extend(c for c in children.get(link, []) if c not in seen)
    loop = sorted(links - seen)
    if loop:
        raise RobotModelError(
            f"{where}: kinematic loop through links {loop} (not reachable from the root "
            f"{roots[0]!r}); a URDF is a tree"
        )
    # inertias of the links welded to the root never enter the dynamics: not checked
    still, todo = set(), [roots[0]]
    while todo:
        name = todo.pop()
        still.add(name)
        todo.extend(fixed.get(name, []))
    moving = [element for element in root.findall("link") if element.get("name") not in still]
    for element in moving:
        inertial = element.find("inertial")
        if inertial is not None:
            _check_origin(inertial, f"link {element.get('name')!r} inertial origin", where)
    return check_inertias(moving, where, repair=repair_inertia)


def check_model(model: pin.Model, where: str) -> None:
    """Refuse a Pinocchio model without moving joints or with an unphysical body inertia.

    Parameters
    ----------
    model
        The model after locked joints were removed (each body merged with the
        links fixed to it).
    where
        How to name the source in messages.

    Raises
    ------
    RobotModelError
        Naming the joint whose (merged) body is at fault.
    """
    if model.nv == 0:
        raise RobotModelError(
            f"{where}: the robot has no moving joint (only fixed joints, or all locked); "
            "flexjoint needs at least one revolute or prismatic joint"
        )
    for jid in range(1, model.njoints):
        problem = inertia_problem(np.asarray(model.inertias[jid].inertia))
        if problem is not None:
            raise RobotModelError(
                f"{where}: the body moved by joint {model.names[jid]!r} has {problem}, which "
                "no body has: fix its <inertial> elements"
            )


@contextlib.contextmanager
def pinocchio_stderr() -> Iterator[list[str]]:
    """Capture what C++ code writes on file descriptor 2 inside the block.

    Yields a list that holds the captured text (one string) after the block; the
    text is also echoed to ``sys.stderr`` (warnings) unless the block raised or
    the text reports an ``Error:`` (the caller then puts it into its error message).
    """
    captured: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no usable fd 2 (embedded interpreters)
        yield captured
        return
    raised = False
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield captured
        except BaseException:
            raised = True
            raise
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            text = tmp.read().decode(errors="replace").strip()
            captured.append(text)
            if text and not raised and "Error:" not in text:  # errors: for the caller
                print(text, file=sys.stderr)


F = TypeVar("F", bound=Callable[..., Any])


def joint_arrays(count: int = 1, what: str | None = None) -> Callable[[F], F]:
    """Name wrong-sized joint arrays given to a method (``count`` (n,) arrays first).

    Pinocchio's shape error for a wrong-sized array becomes a :class:`RobotModelError`
    naming the shapes. Nothing is checked on the way in (the hot path costs nothing extra); only a
    ``ValueError`` / ``TypeError`` raised inside is examined.
    """

    def decorate(method: F) -> F:
        @functools.wraps(method)
        def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
            try:
                return method(self, *args, **kwargs)
            except (ValueError, TypeError):
                n = int(self.n)
                shapes = [np.shape(a) for a in args[:count] if a is not None]
                if any(s != (n,) for s in shapes):
                    raise RobotModelError(
                        f"{what or method.__name__} needs joint arrays of shape ({n},) "
                        f"[rad, rad/s], got shapes {shapes}"
                    ) from None
                raise

        return wrapper  # type: ignore[return-value]

    return decorate


def check_constraint_frames(
    model: pin.Model, constraints: Sequence[Any], frame_ids: Sequence[int]
) -> None:
    """Refuse a constraint on a frame welded to the world (it never moves).

    Raises
    ------
    ConstraintError
        Naming the constraint and its frame.
    """
    for c, fid in zip(constraints, frame_ids, strict=True):
        if model.frames[fid].parentJoint == 0:
            raise ConstraintError(
                f"{type(c).__name__} constrains frame {c.frame!r}, which never moves (it is fixed "
                "to the base, before the first joint); constrain a frame on a moving link, e.g. "
                "the tool"
            )


def resolve_frame(model: pin.Model, frame: str | int) -> int:
    """Index of a frame given by name, by index, or by ``"name@parent_joint"`` / ``"name:TYPE"``.

    Parameters
    ----------
    frame
        A frame name used once in the model; a frame index (int); or, when a name
        is used by several frames, the name with its parent joint (``"tool@joint6"``)
        or its Pinocchio frame type (``"tool:BODY"``, ``"tool:FIXED_JOINT"``).

    Raises
    ------
    UnknownNameError
        No frame matches.
    AmbiguousNameError
        Several frames match; the message lists them with their indices, parent
        joints and types, and how to choose.
    """
    frames = list(model.frames)
    if isinstance(frame, (int, np.integer)) and not isinstance(frame, bool):
        if not 0 <= int(frame) < len(frames):
            raise UnknownNameError(
                f"frame index {int(frame)} does not exist; the model has frames "
                f"0..{len(frames) - 1}"
            )
        return int(frame)
    if not isinstance(frame, str) or not frame:
        raise UnknownNameError(f"a frame is a non-empty name or an index, got {frame!r}")
    name, joint, kind = frame, None, None
    if "@" in frame and not any(f.name == frame for f in frames):
        name, joint = frame.rsplit("@", 1)
    elif ":" in frame and not any(f.name == frame for f in frames):
        name, kind = frame.rsplit(":", 1)
    matches = [
        i
        for i, f in enumerate(frames)
        if f.name == name
        and (joint is None or model.names[f.parentJoint] == joint)
        and (kind is None or str(f.type).rsplit(".", 1)[-1] == kind)
    ]
    if not matches:
        known = sorted({f.name for f in frames})
        raise UnknownNameError(f"frame {frame!r} does not exist; frames are {known}")
    if len(matches) > 1:
        listed = "; ".join(
            f"index {i}: {str(frames[i].type).rsplit('.', 1)[-1]} on joint "
            f"{model.names[frames[i].parentJoint]!r}, "
            f"at {np.round(frames[i].placement.translation, 6).tolist()} [m] in it"
            for i in matches
        )
        ways = [f"by index (e.g. frame={matches[0]})"]
        parents = [model.names[frames[i].parentJoint] for i in matches]
        if len(set(parents)) == len(parents):
            ways.append(f"by parent joint (e.g. '{name}@{parents[0]}')")
        kinds = [str(frames[i].type).rsplit(".", 1)[-1] for i in matches]
        if len(set(kinds)) == len(kinds):
            ways.append(f"by frame type (e.g. '{name}:{kinds[-1]}')")
        raise AmbiguousNameError(
            f"frame name {frame!r} is used by {len(matches)} frames ({listed}); choose one "
            + " or ".join(ways)
        )
    return matches[0]


__all__ = [
    "check_constraint_frames",
    "check_model",
    "check_urdf_tree",
    "joint_arrays",
    "pinocchio_stderr",
    "resolve_frame",
]
