"""The controller interface: a measurement (A1) in, an input torque out."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexjoint.exceptions import ControllerError
from flexjoint.native.schema import MEMORY, Dims
from flexjoint.plant.measurement import Measurement


@dataclass(frozen=True, slots=True)
class ControlOutput:
    """What a controller returns at one tick.

    Attributes
    ----------
    u
        Input torque (n,) [N m], held until the next tick.
    tau_sd
        Desired joint torque (n,) [N m] (equal to ``u`` for the rigid baseline).
    q_des
        Desired link angles (n,) [rad] for the log, or None: then the simulator
        asks :meth:`Controller.desired_configuration` (outside the timed step).
    lam_des
        Desired multipliers (kappa,).
    extras
        Controller state to log, e.g. ``{"P_hat": (r,)}``.
    """

    u: np.ndarray
    tau_sd: np.ndarray
    q_des: np.ndarray | None
    lam_des: np.ndarray
    extras: Mapping[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class NativeLoopHandle:
    """What the whole-run native loop needs of a controller: its public handle for one run.

    A controller declares it by :meth:`Controller.native_loop_handle` (after
    :meth:`Controller.native_loop_reason` said None).

    Attributes
    ----------
    dims
        The sizes of its schemas (:mod:`flexjoint.native.schema`).
    kernel
        The compiled controller step, or None: a constant input ``u_const`` (n,) [N m].
    rotor
        The controller feeds back ``q_m, q_m'`` as its "q".
    lam_d
        ``lambda_d`` (kappa,) [N] if constant, else its value at t = 0.
    lam_profile
        ``lambda_d`` at each tick (N, kappa) [N] of a force trajectory, or None.
    memory
        The controller state as the flat :data:`~flexjoint.native.schema.MEMORY` vector.
    has_differences
        The memory's previous ``tau_sd``, ``tau_sd'`` are set.
    adopt
        ``adopt(memory, has_differences)``: take the state the kernel left (also after an
        interrupted run).
    """

    dims: Dims
    kernel: Any = None
    u_const: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rotor: bool = False
    lam_d: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lam_profile: np.ndarray | None = None
    memory: np.ndarray = field(default_factory=lambda: np.zeros(0))
    has_differences: bool = False
    adopt: Callable[[np.ndarray, bool], None] | None = None


def replaced(obj: Any, base: type, names: tuple[str, ...]) -> list[str]:
    """The methods of ``names`` that ``obj`` does not run as ``base`` defines them.

    Set on the object, or overridden by its class: ``["TypeName.method", ...]``.
    """
    return [
        f"{type(obj).__name__}.{m}"
        for m in names
        if m in vars(obj) or getattr(type(obj), m, None) is not getattr(base, m)
    ]


class Controller(ABC):
    """A digital controller run every ``period`` seconds.

    It sees only :class:`~flexjoint.plant.measurement.Measurement` objects (A1), its
    references and its own model. Subclasses that need rotor angles set
    ``uses_rotor_angles = True`` and receive a
    :class:`~flexjoint.plant.measurement.RotorMeasurement`.
    """

    uses_rotor_angles: bool = False
    period: float = 1e-3

    def reset(self) -> None:  # noqa: B027 - optional hook
        """Clear internal state (integrators, estimates, differencing memory)."""

    @abstractmethod
    def step(self, measurement: Measurement) -> ControlOutput:
        """Compute the input for the coming control period."""

    def native_loop_reason(self, n: int, kappa: int, sensors: bool = False) -> str | None:
        """Why the whole-run native loop cannot run this controller (None: it can).

        ``n``, ``kappa``: the plant's joints and constraint rows; ``sensors``: the run
        has sensors. A controller without a compiled step says so (this default).
        """
        return f"{type(self).__name__} does not run a compiled step"

    def native_loop_handle(self, times: np.ndarray) -> NativeLoopHandle:
        """The handle of a run at ``times`` (N,) [s] (only where the reason was None)."""
        raise ControllerError(f"{type(self).__name__} has no native loop handle")

    def desired_configuration(self, t: float) -> np.ndarray | None:
        """Desired link angles (n,) [rad] at t for the log (None if the controller has none)."""
        return None

    def desired_configurations(self, times: np.ndarray) -> np.ndarray | None:
        """:meth:`desired_configuration` at each of ``times`` (N,) [s]: (N, n) [rad] or None.

        The simulator calls this once, after the run, for the ticks whose output had
        no ``q_des``; subclasses may answer in one batch.
        """
        rows = [self.desired_configuration(float(t)) for t in np.asarray(times).reshape(-1)]
        if not rows or any(r is None for r in rows):
            return None
        return np.array(rows, dtype=float)


class ConstantTorque(Controller):
    """Open loop: a constant input torque ``u`` [N m] (e.g. zero, to watch the plant).

    Parameters
    ----------
    u
        Torque (n,) [N m].
    kappa
        Number of constraint rows (for the logged ``lam_des``).
    """

    def __init__(self, u: np.ndarray, kappa: int = 0) -> None:
        self.u = np.asarray(u, dtype=float)
        if self.u.ndim != 1 or not np.all(np.isfinite(self.u)):
            raise ControllerError(f"u must be a finite (n,) array, got {u!r}")
        self.kappa = int(kappa)

    def native_loop_reason(self, n: int, kappa: int, sensors: bool = False) -> str | None:
        """None where the kernel holds ``u`` itself (see :meth:`Controller.native_loop_reason`)."""
        patched = replaced(self, ConstantTorque, ("step",))
        if patched:
            return f"{', '.join(patched)} is replaced (Python runs it)"
        if sensors:
            return "sensors under a ConstantTorque run in Python"
        if self.u.shape != (n,) or self.kappa != kappa:
            return "the ConstantTorque does not fit the plant (the Python loop says how)"
        return None

    def native_loop_handle(self, times: np.ndarray) -> NativeLoopHandle:
        """The constant input, no kernel, no memory."""
        dims = Dims(self.u.size, self.u.size, self.kappa)
        memory = np.zeros(MEMORY.layout(dims).width)  # (nothing to carry: zeros)
        lam_d = np.zeros(self.kappa)
        return NativeLoopHandle(dims, u_const=self.u.copy(), lam_d=lam_d, memory=memory)

    def step(self, measurement: Measurement) -> ControlOutput:  # noqa: D102
        if measurement.q.shape != self.u.shape:
            raise ControllerError(
                f"ConstantTorque has {self.u.size} torques but the robot has "
                f"{measurement.q.size} joints"
            )
        return ControlOutput(self.u, self.u, measurement.q, np.zeros(self.kappa))


__all__ = ["NativeLoopHandle", "replaced", "ConstantTorque", "ControlOutput", "Controller"]
