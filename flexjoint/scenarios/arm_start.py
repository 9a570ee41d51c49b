"""Where an any-arm run starts: a configuration where the tool on its surface is well conditioned.

:func:`conditioning` rates a configuration for a tool on a surface (the constraint's
Jacobian, and the tool's motion along the surface); :func:`surface_normal` puts a
table under the tool, or a wall for an arm that moves in a horizontal plane;
:func:`starts` tries the neutral configuration, then a fixed list of bent postures
(:data:`POSTURES`), each with the free joints' motion of the run, so the choice is
deterministic and has a name; :func:`check_q0` validates a start that is given.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.controllers.errors import TrajectoryError
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.exceptions import ConstraintError, RobotModelError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.scenarios.arm_postures import (
    POSTURES,
    SAMPLED,
    aimed_postures,
    joint_limits,
    joint_ranges,
    postures,
    sampled_postures,
)
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.scenarios.link_geometry import TOUCHING, table_clearance
from flexjoint.scenarios.table import frame_position
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.system.constraints import Constraint
from flexjoint.system.shapes import Plane, Sphere

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: Smallest :attr:`Conditioning.normal` and :attr:`Conditioning.tangent` of a start [-].
WELL_CONDITIONED = 0.2
#: Size of the free joints' move: [rad] for a revolute joint, [m] for a prismatic one.
MOTION: dict[str, float] = {"revolute": 0.1, "prismatic": 0.01}
#: Radius [m] of the sphere under the tool (``surface="sphere"``).
SPHERE_RADIUS = 0.2
#: Where the start is checked along the reference (samples of the motion).
PATH_SAMPLES = 11


@dataclass(frozen=True)
class Conditioning:
    """How well a tool on a surface can move at a configuration (each in [0, 1]).

    Attributes
    ----------
    normal
        ``|n^T J_p| / s_1(J_p)``: the tool's speed along the surface normal ``n`` that the
        joints can give, relative to its fastest direction (0: the constraint is singular).
    tangent
        ``s_r(P J_p) / s_1(J_p)``, ``P = I - n n^T`` the projection onto the surface's
        tangent plane and ``r`` the rank it has at generic configurations
        (:func:`tangent_rank`): how well the free joints move the tool along the surface
        (0: a stretched arm).
    """

    normal: float
    tangent: float

    def __post_init__(self) -> None:
        for name in ("normal", "tangent"):
            value = float(getattr(self, name))
            if not (np.isfinite(value) and value >= 0):
                raise ScenarioError(f"Conditioning.{name} must be finite and >= 0, got {value!r}")
            object.__setattr__(self, name, value)

    @property
    def worst(self) -> float:
        """The smaller of the two."""
        return min(self.normal, self.tangent)


@dataclass(frozen=True)
class Start:
    """The start of an any-arm run.

    Attributes
    ----------
    name
        ``"neutral"``, ``"given"`` or a name of :data:`POSTURES`.
    q
        The configuration (n,) [rad or m]; the surface goes through the tool there.
    conditioning
        The worst :class:`Conditioning` along the run's motion from it.
    reason
        One line on why this start.
    """

    name: str
    q: np.ndarray
    conditioning: Conditioning
    reason: str

    def __post_init__(self) -> None:
        q = np.array(self.q, dtype=float).reshape(-1)
        if not np.all(np.isfinite(q)):
            raise ScenarioError(f"Start.q must be finite, got {q.tolist()}")
        if not isinstance(self.conditioning, Conditioning):
            raise ScenarioError(
                f"Start.conditioning must be a Conditioning, got {self.conditioning!r}"
            )
        q.setflags(write=False)
        object.__setattr__(self, "q", q)


def _jacobian(robot: FlexibleJointRobot, data: pin.Data, fid: int, q: np.ndarray) -> np.ndarray:
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    return np.array(pin.getFrameJacobian(robot.model, data, fid, LWA)[:3])


def tangent_rank(robot: FlexibleJointRobot, tool: str, normal: np.ndarray) -> int:
    """Rank of the tool's tangential Jacobian ``P J_p`` at generic configurations (<= 2)."""
    data = robot.model.createData()
    fid = robot.frame_id(tool)
    P = np.eye(3) - np.outer(normal, normal)
    rng = np.random.default_rng(0)  # fixed: the same answer every time
    rank = 0
    for _ in range(4):
        q = rng.uniform(-1.0, 1.0, robot.n)
        s = np.linalg.svd(P @ _jacobian(robot, data, fid, q), compute_uv=False)
        rank = max(rank, int(np.sum(s > 1e-6 * max(float(s[0]), 1e-12))))
    return min(rank, 2)


def surface_normal(robot: FlexibleJointRobot, tool: str, q: np.ndarray) -> tuple[np.ndarray, str]:
    """The unit normal (3,) of the surface under ``tool`` at ``q``, and its kind.

    ``"table"``: z up, if the joints can move the tool vertically (at generic
    configurations); else ``"wall"``: the horizontal direction from the tool back to the
    first moving joint's axis (an arm moving in a horizontal plane presses on a wall).
    """
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id(tool)
    rng = np.random.default_rng(1)  # fixed: the same answer every time
    for _ in range(4):
        J = _jacobian(robot, data, fid, rng.uniform(-1.0, 1.0, robot.n))
        if np.linalg.norm(J[2]) > 1e-6 * max(float(np.linalg.norm(J)), 1e-12):
            return np.array([0.0, 0.0, 1.0]), "table"
    pin.framesForwardKinematics(model, data, q)
    d = np.array(data.oMi[1].translation) - np.array(data.oMf[fid].translation)
    d[2] = 0.0
    length = float(np.linalg.norm(d))
    return (d / length if length > 1e-9 else np.array([1.0, 0.0, 0.0])), "wall"


def conditioning(
    robot: FlexibleJointRobot, tool: str, q: np.ndarray, normal: np.ndarray, rank: int
) -> Conditioning:
    """:class:`Conditioning` of ``tool`` at ``q`` (n,) for a surface of unit ``normal`` (3,).

    ``rank``: :func:`tangent_rank` (computed once per arm).
    """
    J = _jacobian(robot, robot.model.createData(), robot.frame_id(tool), q)
    s = np.linalg.svd(J, compute_uv=False)
    if s[0] <= 1e-12:
        return Conditioning(0.0, 0.0)
    P = np.eye(3) - np.outer(normal, normal)
    st = np.linalg.svd(P @ J, compute_uv=False)
    tangent = float(st[rank - 1] / s[0]) if rank else 1.0
    return Conditioning(float(np.linalg.norm(normal @ J) / s[0]), tangent)


def check_q0(robot: FlexibleJointRobot, q0: Any) -> np.ndarray:
    """A given start ``q0``: text ``"v1,v2,..."`` or numbers, n of them, finite, in the limits.

    Raises
    ------
    RobotModelError
        Not numbers, the wrong count, or a value outside its joint's limits (named).
    """
    if isinstance(q0, str):
        try:
            q0 = [float(v) for v in q0.replace(" ", "").split(",") if v]
        except ValueError:
            raise RobotModelError(
                f"q0 {q0!r} must be {robot.n} numbers separated by commas [rad or m]"
            ) from None
    try:
        q = np.asarray(q0, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise RobotModelError(f"q0 {q0!r} must be {robot.n} numbers [rad or m]") from None
    if q.size != robot.n or not np.all(np.isfinite(q)):
        raise RobotModelError(
            f"q0 has {q.size} values {q.tolist()}; {robot.name!r} needs {robot.n} finite ones, "
            f"for joints {list(robot.joint_names)}"
        )
    lo, hi = joint_limits(robot)
    for j, name in enumerate(robot.joint_names):
        if not lo[j] <= q[j] <= hi[j]:
            raise RobotModelError(
                f"q0[{j}] = {q[j]:g} for joint {name!r} is outside its limits "
                f"[{lo[j]:g}, {hi[j]:g}]"
            )
    return q


def _surface(kind: str, tool: str, point: np.ndarray, normal: np.ndarray) -> Constraint:
    if kind == "plane":
        return Plane(tool, point, normal)
    return Sphere(tool, point - SPHERE_RADIUS * normal, SPHERE_RADIUS)


def _moves(robot: FlexibleJointRobot) -> np.ndarray:
    kinds = [robot.model.joints[j].shortname() for j in range(1, robot.model.njoints)]
    return np.array(
        [
            MOTION["prismatic" if "Prismatic" in k or k.startswith("JointModelP") else "revolute"]
            for k in kinds
        ]
    )


def _try(
    robot: FlexibleJointRobot, tool: str, kind: str, q: np.ndarray, duration: float, sign: float
) -> tuple[ConstrainedRobot, Polynomial, Conditioning, float | None]:
    """The system, its motion, its conditioning and the links' clearance to a table [m] or None."""
    normal, _ = surface_normal(robot, tool, q)
    rank = tangent_rank(robot, tool, normal)
    point = frame_position(robot, tool, q)
    surface = _surface(kind, tool, point, normal)
    system = ConstrainedRobot(robot, surface, q_ref=q)
    free = system.independent
    q1 = q[free]
    motion = Polynomial(q1, q1 + sign * _moves(robot)[free], duration, order=9)
    ref = ConstrainedReference(system, motion, 0.0, q_guess=q)
    Q = ref.full_configurations(np.linspace(0.0, duration, PATH_SAMPLES))
    lo, hi = joint_limits(robot)
    if np.any(Q < lo) or np.any(Q > hi):
        return system, motion, Conditioning(0.0, 0.0), None
    worst = min((conditioning(robot, tool, x, normal, rank) for x in Q), key=lambda c: c.worst)
    clear = None
    if kind == "plane":
        joint = robot.model.frames[robot.frame_id(tool)].parentJoint
        found = table_clearance(robot, joint, point, normal, Q)
        clear = None if found is None else found[0]
    return system, motion, worst, clear


def surface_record(constraint: Any, kind: str) -> dict[str, Any]:
    """The surface in the world frame, JSON-ready.

    ``kind`` (``"table"``, ``"wall"`` or ``"sphere"``), a plane's ``point`` [m] and unit
    ``normal``, a sphere's ``center`` [m] and ``radius`` [m].
    """
    if isinstance(constraint, Sphere):
        return {"kind": "sphere", "center": constraint.center.tolist(), "radius": constraint.radius}
    normal = np.asarray(constraint.normal, dtype=float)
    return {
        "kind": kind,
        "point": np.asarray(constraint.point, dtype=float).tolist(),
        "normal": (normal / np.linalg.norm(normal)).tolist(),
    }


def starts(
    robot: FlexibleJointRobot, tool: str, surface: str, duration: float, q0: Any = None
) -> Iterator[tuple[Start, ConstrainedRobot, Polynomial]]:
    """Starts in the order they are tried: each with its system and the free joints' motion.

    Without ``q0``: the neutral configuration (clipped into the limits) and the bent
    postures of :data:`~.arm_start.POSTURES`, in that order, whose worst conditioning
    along the motion (the free joints moved by +:data:`MOTION`, else by -) is at least
    :data:`~.arm_start.WELL_CONDITIONED` with every joint within its limits and whose
    links keep clear of a table; if none is clear, the same for the tool pointing down in
    front of the base (:func:`~.arm_postures.aimed_postures`), then for sampled
    configurations (:func:`~.arm_postures.sampled_postures`); then the others, best first,
    those whose links cross the table last. With ``q0`` (:func:`check_q0`): only that start.

    Raises
    ------
    ScenarioError
        No posture puts the tool on the surface with a regular constraint.
    """
    if q0 is not None:
        q = check_q0(robot, q0)
        system, motion, cond, clear = _try(robot, tool, surface, q, duration, 1.0)
        says = _says(cond) + (
            "" if clear is None else f"; links {clear * 1e3:.3g} mm from the table"
        )
        yield Start("given", q, cond, f"given ({says})"), system, motion
        return
    rest: list[tuple[float, tuple[Start, ConstrainedRobot, Polynomial]]] = []
    crossing: list[tuple[float, tuple[Start, ConstrainedRobot, Polynomial]]] = []
    tried = 0  # starts handed out (the caller says why each was left)
    named = postures(robot)
    for k, (name, q) in enumerate(_candidates(robot, tool, named)):
        if k >= len(named) and tried:
            break  # aimed and sampled starts only when no named one is clear of the table
        for sign in (1.0, -1.0):
            try:
                system, motion, cond, clear = _try(robot, tool, surface, q, duration, sign)
            except (ConstraintError, TrajectoryError):  # singular, or leaves the surface
                continue
            says = _says(cond) + ("" if clear is None else f"; links {clear * 1e3:.3g} mm clear")
            if clear is not None and clear < TOUCHING:
                why = "a link other than the tool touches or crosses the table"
                item = (Start(name, q, cond, f"{name}: {why} ({says})"), system, motion)
                crossing.append((clear, item))
                continue
            if cond.worst >= WELL_CONDITIONED:
                why = (
                    "well conditioned"
                    if name.startswith("neutral")
                    else "the first well-conditioned one"
                )
                if clear is not None:
                    why += ", clear of the table"
                tried += 1
                yield Start(name, q, cond, f"{name}: {why} ({says})"), system, motion
                break
            why = f"conditioned below {WELL_CONDITIONED:g}, the best left"
            rest.append(
                (cond.worst, (Start(name, q, cond, f"{name}: {why} ({says})"), system, motion))
            )
    if not rest and not crossing and tried:
        return
    if not rest and not crossing:
        raise ScenarioError(
            f"no start of {robot.name!r} puts {tool!r} on a {surface} with a regular "
            f"constraint; give one with q0= (ranges {np.round(joint_ranges(robot), 3).tolist()})"
        )
    for _, item in sorted(rest, key=lambda r: -r[0]):
        yield item
    for _, item in sorted(crossing, key=lambda r: -r[0]):  # the last resort: least crossing
        yield item


def _candidates(
    robot: FlexibleJointRobot, tool: str, named: list[tuple[str, np.ndarray]]
) -> Iterator[tuple[str, Any]]:
    """The named postures, then the aimed ones, then the sampled ones (each made when reached)."""
    yield from named
    yield from aimed_postures(robot, tool)
    yield from sampled_postures(robot, tool)


def choose_start(
    robot: FlexibleJointRobot, tool: str, surface: str, duration: float, q0: Any = None
) -> tuple[Start, ConstrainedRobot, Polynomial]:
    """The first of :func:`starts`."""
    return next(iter(starts(robot, tool, surface, duration, q0)))


def _says(c: Conditioning) -> str:
    return f"conditioning along the motion: normal {c.normal:.3g}, tangent {c.tangent:.3g}"


__all__ = [
    "MOTION",
    "PATH_SAMPLES",
    "POSTURES",
    "SAMPLED",
    "SPHERE_RADIUS",
    "WELL_CONDITIONED",
    "Conditioning",
    "Start",
    "check_q0",
    "choose_start",
    "conditioning",
    "joint_limits",
    "joint_ranges",
    "postures",
    "sampled_postures",
    "starts",
    "surface_normal",
    "surface_record",
    "tangent_rank",
]
