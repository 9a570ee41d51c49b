"""The controller interface: a measurement (A1) in, an input torque out."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from flexjoint.exceptions import ControllerError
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

    def step(self, measurement: Measurement) -> ControlOutput:  # noqa: D102
        if measurement.q.shape != self.u.shape:
            raise ControllerError(
                f"ConstantTorque has {self.u.size} torques but the robot has "
                f"{measurement.q.size} joints"
            )
        return ControlOutput(self.u, self.u, measurement.q, np.zeros(self.kappa))


__all__ = ["ConstantTorque", "ControlOutput", "Controller"]
