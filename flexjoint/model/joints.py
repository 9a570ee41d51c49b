"""Continuous joints as revolute joints: one angle per joint instead of ``(cos, sin)``.

A URDF ``continuous`` joint becomes, in Pinocchio, a *revolute unbounded* joint
(``JointModelRUBX``/``RUBY``/``RUBZ``, or ``JointModelRevoluteUnboundedUnaligned``)
whose configuration is ``(cos theta, sin theta)``: ``nq = 2``, ``nv = 1``.
Flexible-joint dynamics need one coordinate per joint (the spring torque
``K_s (q_m - q)`` subtracts angles), so :func:`revolute_model` rebuilds the
model with the matching revolute joint (``RX``/``RY``/``RZ`` or
``RevoluteUnaligned`` about the same axis) and no position limit. The joint
coordinate is the angle ``theta`` [rad]; the joint placement, the body inertia
and every frame stay the same, so ``D(q)``, ``C(q, q')`` and ``G(q)`` are those
of the unbounded joint at that angle (an angle and the same angle plus
``2 pi`` are two coordinates of one pose). Both backends then run the robot
unchanged: the kernels rebuild revolute joints (docs/arms_loading.md).
:func:`reduced_model` locks joints (Pinocchio's ``buildReducedModel``, also for
a joint that has the name of a link).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import overload

import numpy as np
import pinocchio as pin

#: Pinocchio's unbounded revolute joints (shortname) -> the revolute joint that replaces them.
UNBOUNDED_TO_REVOLUTE = {
    "JointModelRUBX": "JointModelRX",
    "JointModelRUBY": "JointModelRY",
    "JointModelRUBZ": "JointModelRZ",
    "JointModelRevoluteUnboundedUnaligned": "JointModelRevoluteUnaligned",
}

#: Model vectors with one entry per velocity coordinate (copied joint by joint).
_PER_DOF = (
    "armature",
    "damping",
    "friction",
    "rotorInertia",
    "rotorGearRatio",
    "effortLimit",
    "velocityLimit",
    "lowerEffortLimit",
    "upperEffortLimit",
    "lowerVelocityLimit",
    "upperVelocityLimit",
    "lowerDryFrictionLimit",
    "upperDryFrictionLimit",
)
#: Model vectors with one entry per configuration coordinate.
_PER_CONFIG = ("lowerPositionLimit", "upperPositionLimit", "positionLimitMargin")


def is_unbounded(joint: pin.JointModel) -> bool:
    """Whether ``joint`` is one of Pinocchio's unbounded revolute (continuous) joints."""
    return joint.shortname() in UNBOUNDED_TO_REVOLUTE


def continuous_joints(model: pin.Model) -> tuple[str, ...]:
    """Names of the continuous (unbounded revolute) joints of ``model``, in model order."""
    return tuple(model.names[j] for j in range(1, model.njoints) if is_unbounded(model.joints[j]))


def _axis(model: pin.Model, jid: int) -> np.ndarray:
    """Axis (3,) of joint ``jid`` in its own frame: the angular part of its motion subspace.

    (Pinocchio's Python bindings do not expose the axis of an unbounded unaligned joint.)
    """
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    J = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.LOCAL)
    return np.array(J[3:, model.joints[jid].idx_v], dtype=float)


def _revolute(model: pin.Model, jid: int) -> pin.JointModel:
    kind = UNBOUNDED_TO_REVOLUTE[model.joints[jid].shortname()]
    if kind == "JointModelRevoluteUnaligned":
        return pin.JointModelRevoluteUnaligned(_axis(model, jid))
    return getattr(pin, kind)()


def _vectors(model: pin.Model, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The model's vectors among ``names`` (those this Pinocchio version has)."""
    found = {}
    for name in names:
        value = getattr(model, name, None)
        if isinstance(value, np.ndarray):
            found[name] = np.array(value, dtype=float)
    return found


def revolute_model(model: pin.Model) -> pin.Model:
    """A copy of ``model`` whose continuous joints are revolute joints without a limit.

    Parameters
    ----------
    model
        Any Pinocchio model; it is not modified.

    Returns
    -------
    pin.Model
        A new model with the same joints (names, order, parents, placements),
        bodies and frames; each unbounded revolute joint (``nq = 2``: cos, sin)
        is replaced by the revolute joint about the same axis (``nq = 1``: the
        angle [rad]) with position limits of +-``float max`` (none). Without
        continuous joints it is a plain copy.
    """
    if not continuous_joints(model):
        return pin.Model(model)
    new = pin.Model()
    new.name = model.name
    new.gravity = model.gravity
    per_dof, per_config = _vectors(model, _PER_DOF), _vectors(model, _PER_CONFIG)
    new_dof: dict[str, list[float]] = {k: [] for k in per_dof}
    new_config: dict[str, list[float]] = {k: [] for k in per_config}
    for j in range(1, model.njoints):
        joint = model.joints[j]
        unbounded = is_unbounded(joint)
        replacement = _revolute(model, j) if unbounded else joint
        jid = new.addJoint(
            int(model.parents[j]), replacement, model.jointPlacements[j], model.names[j]
        )
        if jid != j:  # addJoint appends: the indices stay those of the original model
            raise AssertionError(f"joint {model.names[j]!r} got index {jid}, not {j}")
        iv, iq = joint.idx_v, joint.idx_q
        for key, values in per_dof.items():
            new_dof[key].extend(values[iv : iv + joint.nv])
        for key, values in per_config.items():
            if unbounded:
                free = {"lowerPositionLimit": -np.finfo(float).max}
                new_config[key].append(free.get(key, np.finfo(float).max))
                if key == "positionLimitMargin":
                    new_config[key][-1] = 0.0
            else:
                new_config[key].extend(values[iq : iq + joint.nq])
    for frame in list(model.frames)[1:]:  # frame 0 is the universe, already there
        new.addFrame(pin.Frame(frame), False)
    for j in range(1, model.njoints):  # after the frames, so that nothing is added twice
        new.inertias[j] = model.inertias[j]
    for key, column in {**new_dof, **new_config}.items():
        setattr(new, key, np.array(column, dtype=float))
    return new


@overload
def reduced_model(
    model: pin.Model, joint_ids: Sequence[int], q_lock: np.ndarray, geometry: None = None
) -> pin.Model: ...


@overload
def reduced_model(
    model: pin.Model, joint_ids: Sequence[int], q_lock: np.ndarray, geometry: pin.GeometryModel
) -> tuple[pin.Model, pin.GeometryModel]: ...


def reduced_model(
    model: pin.Model,
    joint_ids: Sequence[int],
    q_lock: np.ndarray,
    geometry: pin.GeometryModel | None = None,
) -> pin.Model | tuple[pin.Model, pin.GeometryModel]:
    """``pin.buildReducedModel`` that also locks a joint named like a frame.

    Pinocchio refuses to lock a joint whose name another frame has too (so100's
    ``gripper`` joint and link): such a joint is locked under a unique name, and
    the frame it becomes gets its name back. ``model`` is not modified.

    Parameters
    ----------
    model
        The full model.
    joint_ids
        Indices of the joints to lock.
    q_lock
        (model.nq,) configuration the locked joints are fixed at [rad or m].
    geometry
        A geometry model of ``model`` to reduce with it (returned as a pair).
    """
    model = pin.Model(model)
    renamed = {}
    for jid in joint_ids:
        name = model.names[jid]
        if sum(f.name == name for f in model.frames) > 1:
            unique = f"{name}#locked"
            renamed[unique] = name
            model.names[jid] = unique
            for frame in model.frames:
                if frame.name == name and frame.type == pin.FrameType.JOINT:
                    frame.name = unique
    if geometry is None:
        reduced = pin.buildReducedModel(model, list(joint_ids), q_lock)
        geom = None
    else:
        reduced, geom = pin.buildReducedModel(model, geometry, list(joint_ids), q_lock)
    for frame in reduced.frames:
        frame.name = renamed.get(frame.name, frame.name)
    return reduced if geom is None else (reduced, geom)


__all__ = [
    "UNBOUNDED_TO_REVOLUTE",
    "continuous_joints",
    "is_unbounded",
    "reduced_model",
    "revolute_model",
]
