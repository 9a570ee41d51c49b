"""The low-level loader of the compiled kernels: which modules import, and the backend choice.

This module imports nothing of flexjoint but its exceptions, so any module
(:mod:`flexjoint.system.constrained_robot`, :mod:`flexjoint.system.sigma`, the plant, the
controllers)
may use it without an import circle.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from flexjoint.exceptions import FlexJointError
from flexjoint.native.errors import NativeUnavailableError

#: Values of the ``backend`` options of :class:`~flexjoint.plant.plant.Plant` and the controllers.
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


def kernels_module() -> ModuleType | None:
    """``flexjoint._native_kernels`` (plant, kinematics, sigma, controller step, whole-run loop).

    None if it was not built. One module of translation units compiled side by side
    (``cpp/bindings/bind_*.cpp``) that share the Pinocchio instances compiled once.
    """
    return _module("_native_kernels")


def plant_module() -> ModuleType | None:
    """The module of the plant, kinematics and sigma kernels (:func:`kernels_module`)."""
    return kernels_module()


def control_module() -> ModuleType | None:
    """The module of the controller-step kernel (:func:`kernels_module`)."""
    return kernels_module()


def sensors_module() -> ModuleType | None:
    """``flexjoint._native_sensors`` (the sensor pipeline), or None if it was not built."""
    return _module("_native_sensors")


def available() -> bool:
    """True when the compiled kernels import."""
    return kernels_module() is not None


def unavailable_reason() -> str | None:
    """Why :func:`available` is False (None when it is True)."""
    if available():
        return None
    return "; ".join(_errors.values()) + (
        " - reinstall flexjoint with a C++ compiler (g++) present: pip install -e ."
    )


def require_plant_module() -> ModuleType:
    """:func:`plant_module`, or :class:`NativeUnavailableError` saying why it is missing."""
    module = plant_module()
    if module is None:
        raise NativeUnavailableError(str(unavailable_reason()))
    return module


def require_control_module() -> ModuleType:
    """:func:`control_module`, or :class:`NativeUnavailableError` saying why it is missing."""
    module = control_module()
    if module is None:
        raise NativeUnavailableError(str(unavailable_reason()))
    return module


def resolve_backend(backend: str, reason: str | None, what: str) -> bool:
    """True to use the native kernel: ``"auto"`` when ``reason`` is None, ``"native"`` or raise.

    Raises
    ------
    FlexJointError
        ``backend`` is not one of :data:`BACKENDS`.
    NativeUnavailableError
        ``backend="native"`` and ``reason`` says why the kernel cannot run ``what``.
    """
    if backend not in BACKENDS:
        raise FlexJointError(f"unknown backend {backend!r} for {what}; use one of {BACKENDS}")
    if backend == "python":
        return False
    if reason is None:
        return True
    if backend == "native":
        raise NativeUnavailableError(f"{what} cannot run natively: {reason}; use backend='python'")
    return False


__all__ = [
    "BACKENDS",
    "available",
    "control_module",
    "kernels_module",
    "plant_module",
    "require_control_module",
    "require_plant_module",
    "resolve_backend",
    "sensors_module",
    "unavailable_reason",
]
