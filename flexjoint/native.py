"""The optional compiled kernels: the plant, its integrator and the controller steps in C++.

``pip install`` builds two extension modules against Pinocchio's C++ headers
(``flexjoint._native_plant`` and ``flexjoint._native_control``, sources in
``flexjoint/_native/``). They rebuild the link model from the plain arrays of
:func:`system_arrays`, so they use no Pinocchio library at run time. Each
kernel mirrors a Python implementation, which stays the reference: the tests
pin the two together on the same inputs (about 1e-12).

The kernels cover revolute and prismatic joints and the built-in constraints
(:class:`~flexjoint.constraints.Sphere`, :class:`~flexjoint.constraints.Plane`,
:class:`~flexjoint.constraints.Line`). Anything else (a
:class:`~flexjoint.constraints.UserConstraint`, say) runs on the Python path;
:func:`unsupported_reason` says why.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

import numpy as np

from .exceptions import FlexJointError, NativeUnavailableError
from .reduced import ConstrainedRobot

#: Pinocchio joint types the kernels rebuild, with their codes in system.hpp.
JOINT_CODES: dict[str, int] = {
    "JointModelRX": 0,
    "JointModelRY": 1,
    "JointModelRZ": 2,
    "JointModelRevoluteUnaligned": 3,
    "JointModelPX": 4,
    "JointModelPY": 5,
    "JointModelPZ": 6,
    "JointModelPrismaticUnaligned": 7,
}
_UNALIGNED = (3, 7)

#: Status codes of the kernels (system.hpp ``Status``).
OK, SINGULAR, UNREACHABLE = 0, 1, 2

#: Values of the ``backend`` options of :class:`~flexjoint.plant.Plant` and the controllers.
BACKENDS: tuple[str, ...] = ("auto", "native", "python")


_modules: dict[str, ModuleType | None] = {}
_errors: dict[str, str] = {}


def _module(name: str) -> ModuleType | None:
    if name not in _modules:
        try:
            _modules[name] = importlib.import_module(f"flexjoint.{name}")
        except ImportError as exc:
            _modules[name] = None
            _errors[name] = f"flexjoint.{name} is not built ({exc})"
    return _modules[name]


def plant_module() -> ModuleType | None:
    """``flexjoint._native_plant``, or None if it was not built."""
    return _module("_native_plant")


def control_module() -> ModuleType | None:
    """``flexjoint._native_control``, or None if it was not built."""
    return _module("_native_control")


def available() -> bool:
    """True when both compiled modules import."""
    return plant_module() is not None and control_module() is not None


def unavailable_reason() -> str | None:
    """Why :func:`available` is False (None when it is True)."""
    if available():
        return None
    return "; ".join(_errors.values()) + (
        " - reinstall flexjoint with a C++ compiler (g++) present: pip install -e ."
    )


def unsupported_reason(system: ConstrainedRobot) -> str | None:
    """Why the kernels cannot model ``system`` (None when they can)."""
    reason = unavailable_reason()
    if reason is not None:
        return reason
    model = system.robot.model
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        if kind not in JOINT_CODES:
            return f"joint {model.names[j]!r} is a {kind}, which the native kernels do not cover"
    for c in system.constraints:
        if c._quadratic_form() is None:
            return f"constraint {type(c).__name__} has no closed form for the native kernels"
    return None


def resolve_backend(backend: str, reason: str | None, what: str) -> bool:
    """True to use the native kernel: ``"auto"`` when ``reason`` is None, ``"native"`` or raise."""
    if backend not in BACKENDS:
        raise FlexJointError(f"unknown backend {backend!r} for {what}; use one of {BACKENDS}")
    if backend == "python":
        return False
    if reason is None:
        return True
    if backend == "native":
        raise NativeUnavailableError(f"{what} cannot run natively: {reason}; use backend='python'")
    return False


def system_arrays(system: ConstrainedRobot) -> tuple[Any, ...]:
    """The arguments of ``_native_plant.System`` / system.hpp ``make_system`` for ``system``.

    Link model (joint codes, parents, placements (4 nj, 4), unaligned axes (nj, 3),
    dynamic parameters (nj, 10), armature (n,), gravity (3,) [m/s^2]), the
    constraint frames (parent joints, placements), each constraint's quadratic
    form ``Phi_k = 1/2 d^T H_k d + g_k . d + c_k``, ``d = X - anchor``, and the
    partition (independent and dependent joints, singular tolerance).
    """
    reason = unsupported_reason(system)
    if reason is not None:
        raise NativeUnavailableError(reason)
    model = system.robot.model
    nj = model.njoints - 1
    codes, parents = [], []
    placements = np.zeros((4 * nj, 4))
    axes = np.zeros((nj, 3))
    params = np.zeros((nj, 10))
    for i in range(nj):
        j = i + 1
        code = JOINT_CODES[model.joints[j].shortname()]
        codes.append(code)
        parents.append(int(model.parents[j]))
        placements[4 * i : 4 * i + 4] = model.jointPlacements[j].homogeneous
        if code in _UNALIGNED:
            axes[i] = np.asarray(model.joints[j].extract().axis, dtype=float)
        params[i] = model.inertias[j].toDynamicParameters()
    frame_parents, dims = [], []
    m = len(system.constraints)
    frame_placements = np.zeros((4 * m, 4))
    anchors = np.zeros((m, 3))
    hessians: list[np.ndarray] = []
    gradients: list[np.ndarray] = []
    constants: list[np.ndarray] = []
    for i, (c, fid) in enumerate(zip(system.constraints, system.frame_ids, strict=True)):
        frame = model.frames[fid]
        frame_parents.append(int(frame.parentJoint))
        frame_placements[4 * i : 4 * i + 4] = frame.placement.homogeneous
        form = c._quadratic_form()
        assert form is not None
        anchor, H, g, const = form
        anchors[i] = anchor
        dims.append(c.dim)
        hessians.extend(np.asarray(H, dtype=float).reshape(c.dim, 3, 3))
        gradients.append(np.asarray(g, dtype=float).reshape(c.dim, 3))
        constants.append(np.asarray(const, dtype=float).reshape(c.dim))
    kappa = system.kappa
    return (
        codes,
        parents,
        placements,
        axes,
        params,
        np.array(model.armature, dtype=float),
        np.array(model.gravity.linear, dtype=float),
        frame_parents,
        frame_placements,
        dims,
        anchors,
        np.vstack(hessians) if kappa else np.zeros((0, 3)),
        np.vstack(gradients) if kappa else np.zeros((0, 3)),
        np.concatenate(constants) if kappa else np.zeros(0),
        system.independent.tolist(),
        system.dependent.tolist(),
        system.singular_tol,
    )


def native_system(system: ConstrainedRobot) -> Any:
    """A ``_native_plant.System`` (kinematics, partition, sigma) for ``system``."""
    module = plant_module()
    if module is None:
        raise NativeUnavailableError(str(unavailable_reason()))
    return module.System(*system_arrays(system))


__all__ = [
    "BACKENDS",
    "JOINT_CODES",
    "NativeUnavailableError",
    "available",
    "control_module",
    "native_system",
    "plant_module",
    "resolve_backend",
    "system_arrays",
    "unavailable_reason",
    "unsupported_reason",
]
