"""The seam between a :class:`~flexjoint.system.constrained_robot.ConstrainedRobot` and the kernels.

:func:`system_description` turns a constrained robot into a
:class:`SystemDescription`: named arrays of its link model (the robot of (1)),
its constraints as quadratic forms (4) and its partition (9). The kernels rebuild
their Pinocchio model from it (``SystemDescription`` in system.hpp has the same
fields), so they use no Pinocchio library at run time.

The kernels cover revolute and prismatic joints and the built-in constraints
(:class:`~flexjoint.system.Sphere`, :class:`~flexjoint.system.Plane`,
:class:`~flexjoint.system.Line`); :func:`unsupported_reason` says why anything
else (a :class:`~flexjoint.system.UserConstraint`, say) runs in Python.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from flexjoint.exceptions import FlexJointError
from flexjoint.native.codes import JOINT_KINDS, UNALIGNED, code
from flexjoint.native.errors import NativeUnavailableError
from flexjoint.native.loader import unavailable_reason

if TYPE_CHECKING:
    from flexjoint.system.constrained_robot import ConstrainedRobot


def _ints(value: Any) -> tuple[int, ...]:
    return tuple(int(v) for v in value)


def _matrix(value: Any, name: str, shape: tuple[int, int]) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.size == 0 and shape[0] == 0:
        arr = arr.reshape(shape)
    if arr.shape != shape:
        raise FlexJointError(f"SystemDescription.{name} must have shape {shape}, got {arr.shape}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class SystemDescription:
    """A constrained robot as the kernels read it (nj joints, m constraint frames, kappa rows).

    Attributes
    ----------
    joint_kinds
        (nj,) ``JointKind`` values of the kernels (:mod:`flexjoint.native.codes`).
    parents
        (nj,) parent joint of each joint (Pinocchio order, 0 the universe).
    placements
        (4 nj, 4) stacked homogeneous joint placements in the parent frame [m].
    axes
        (nj, 3) axis of each unaligned joint (zero rows for the others).
    inertial_parameters
        (nj, 10) dynamic parameters ``(m, m c, I)`` of each link [kg, kg m, kg m^2].
    armature
        (n,) Pinocchio armature [kg m^2].
    gravity
        (3,) [m/s^2].
    frame_parents
        (m,) parent joint of each constraint frame.
    frame_placements
        (4 m, 4) stacked homogeneous placements of those frames in their joints [m].
    dims
        (m,) rows of each constraint (they sum to kappa).
    anchors
        (m, 3) the point of each form ``Phi_k = 1/2 d^T H_k d + g_k . d + c_k``,
        ``d = X - anchor`` [m] (eq. (4)).
    hessians
        (3 kappa, 3) ``H_k`` of row k in rows 3k..3k+2.
    gradients
        (kappa, 3) ``g_k``.
    constants
        (kappa,) ``c_k``.
    independent, dependent
        (n - kappa,) and (kappa,) joints of ``q^1`` and ``q^2`` (eq. (9)).
    singular_tol
        Tolerance of the ``dPsi/dq^2`` singularity test.

    Raises
    ------
    FlexJointError
        A field whose shape does not fit the others (named in the message).
    """

    joint_kinds: tuple[int, ...]
    parents: tuple[int, ...]
    placements: np.ndarray
    axes: np.ndarray
    inertial_parameters: np.ndarray
    armature: np.ndarray
    gravity: np.ndarray
    frame_parents: tuple[int, ...]
    frame_placements: np.ndarray
    dims: tuple[int, ...]
    anchors: np.ndarray
    hessians: np.ndarray
    gradients: np.ndarray
    constants: np.ndarray
    independent: tuple[int, ...]
    dependent: tuple[int, ...]
    singular_tol: float

    def __post_init__(self) -> None:
        put = object.__setattr__
        for name in ("joint_kinds", "parents", "frame_parents", "dims", "independent", "dependent"):
            put(self, name, _ints(getattr(self, name)))
        nj, m = len(self.joint_kinds), len(self.frame_parents)
        kappa = sum(self.dims)
        if len(self.parents) != nj or len(self.dims) != m:
            raise FlexJointError(
                f"SystemDescription: parents ({len(self.parents)}) must have one entry per "
                f"joint ({nj}) and dims ({len(self.dims)}) one per constraint frame ({m})"
            )
        n = len(self.independent) + len(self.dependent)
        if len(self.dependent) != kappa:
            raise FlexJointError(
                f"SystemDescription.dependent must have kappa = {kappa} joints, "
                f"got {len(self.dependent)}"
            )
        shapes = {
            "placements": (4 * nj, 4),
            "axes": (nj, 3),
            "inertial_parameters": (nj, 10),
            "frame_placements": (4 * m, 4),
            "anchors": (m, 3),
            "hessians": (3 * kappa, 3),
            "gradients": (kappa, 3),
        }
        for name, shape in shapes.items():
            put(self, name, _matrix(getattr(self, name), name, shape))
        for name, size in (("armature", n), ("gravity", 3), ("constants", kappa)):
            arr = np.array(getattr(self, name), dtype=float).reshape(-1)
            if arr.shape != (size,):
                raise FlexJointError(
                    f"SystemDescription.{name} must have shape ({size},), got {arr.shape}"
                )
            arr.setflags(write=False)
            put(self, name, arr)
        put(self, "singular_tol", float(self.singular_tol))

    def to_native(self, module: ModuleType) -> Any:
        """The ``SystemDescription`` struct of the compiled ``module`` with these fields."""
        return module.SystemDescription(
            **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        )


def unsupported_reason(system: ConstrainedRobot) -> str | None:
    """Why the kernels cannot model ``system`` (None when they can)."""
    reason = unavailable_reason()
    if reason is not None:
        return reason
    model = system.robot.model
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        if kind not in JOINT_KINDS:
            return f"joint {model.names[j]!r} is a {kind}, which the native kernels do not cover"
    for c in system.constraints:
        if c.quadratic_form() is None:
            return f"constraint {type(c).__name__} has no closed form for the native kernels"
    return None


def system_description(system: ConstrainedRobot) -> SystemDescription:
    """The :class:`SystemDescription` of ``system`` (its robot, constraints and partition).

    Raises
    ------
    NativeUnavailableError
        The kernels are not built or do not cover ``system`` (:func:`unsupported_reason`).
    """
    reason = unsupported_reason(system)
    if reason is not None:
        raise NativeUnavailableError(reason)
    model = system.robot.model
    nj = model.njoints - 1
    kinds, parents = [], []
    placements = np.zeros((4 * nj, 4))
    axes = np.zeros((nj, 3))
    params = np.zeros((nj, 10))
    for i in range(nj):
        j = i + 1
        kind = JOINT_KINDS[model.joints[j].shortname()]
        kinds.append(code("JointKind", kind))
        parents.append(int(model.parents[j]))
        placements[4 * i : 4 * i + 4] = model.jointPlacements[j].homogeneous
        if kind in UNALIGNED:
            axes[i] = np.asarray(model.joints[j].extract().axis, dtype=float)
        params[i] = model.inertias[j].toDynamicParameters()
    m = len(system.constraints)
    frame_parents, dims = [], []
    frame_placements = np.zeros((4 * m, 4))
    anchors = np.zeros((m, 3))
    hessians: list[np.ndarray] = [np.zeros((0, 3))]
    gradients: list[np.ndarray] = [np.zeros((0, 3))]
    constants: list[np.ndarray] = [np.zeros(0)]
    for i, (c, fid) in enumerate(zip(system.constraints, system.frame_ids, strict=True)):
        frame = model.frames[fid]
        frame_parents.append(int(frame.parentJoint))
        frame_placements[4 * i : 4 * i + 4] = frame.placement.homogeneous
        form = c.quadratic_form()
        assert form is not None  # unsupported_reason checked it
        anchor, H, g, const = form
        anchors[i] = anchor
        dims.append(c.dim)
        hessians.append(np.asarray(H, dtype=float).reshape(3 * c.dim, 3))
        gradients.append(np.asarray(g, dtype=float).reshape(c.dim, 3))
        constants.append(np.asarray(const, dtype=float).reshape(c.dim))
    return SystemDescription(
        joint_kinds=tuple(kinds),
        parents=tuple(parents),
        placements=placements,
        axes=axes,
        inertial_parameters=params,
        armature=np.array(model.armature, dtype=float),
        gravity=np.array(model.gravity.linear, dtype=float),
        frame_parents=tuple(frame_parents),
        frame_placements=frame_placements,
        dims=tuple(dims),
        anchors=anchors,
        hessians=np.vstack(hessians),
        gradients=np.vstack(gradients),
        constants=np.concatenate(constants),
        independent=tuple(system.independent.tolist()),
        dependent=tuple(system.dependent.tolist()),
        singular_tol=system.singular_tol,
    )


__all__ = ["SystemDescription", "system_description", "unsupported_reason"]
