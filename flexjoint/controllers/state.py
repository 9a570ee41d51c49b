"""The state of a composed controller: one immutable value passed into and out of each tick.

A :class:`~flexjoint.controllers.two_stage.TwoStageController` or
:class:`~flexjoint.controllers.rigid.RigidBaselineController` owns one
:class:`ControllerState`. Its Python step and its compiled step are both functions
``(measurement, state) -> (output, new state)``, so the two backends can take
turns on one run with nothing handed over by hand.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from flexjoint.estimation.base import EstimatorState
from flexjoint.exceptions import ControllerError


def _frozen(value: np.ndarray, name: str) -> np.ndarray:
    """A read-only float64 1-D array of ``value`` (a copy unless it is read-only already)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 1:
        raise ControllerError(f"controller state {name} must be a 1-D array, got shape {arr.shape}")
    if arr.flags.writeable:
        arr = arr.copy()
        arr.setflags(write=False)
    return arr


@dataclass(frozen=True, slots=True)
class ControllerState:
    """What a composed controller carries from one tick to the next.

    Attributes
    ----------
    z
        Force integral ``z = int (lambda - lambda_d) dt`` (kappa,) [N s] of (17)/(25).
    P_hat
        Inertial parameter estimate of the adaptive stage (25)+(31), (10 n,) or the
        base parameters (r,); None for stages that do not adapt.
    tau_sd_prev
        ``tau_sd`` (n,) [N m] of the previous tick (the backward differences of the
        two-stage controller); None before the first tick and for the rigid baseline.
    tau_sd_dot_prev
        ``tau_sd'`` (n,) [N m/s] of the previous tick; None exactly when
        ``tau_sd_prev`` is None.
    estimator
        The state of the controller's estimation stage (docs/estimation.md), or
        None for a controller that reads its sensors directly.

    Raises
    ------
    ControllerError
        An entry that is not a 1-D array, or only one of the two
        differencing entries given, or differencing entries of unequal length.
    """

    z: np.ndarray
    P_hat: np.ndarray | None = None
    tau_sd_prev: np.ndarray | None = None
    tau_sd_dot_prev: np.ndarray | None = None
    estimator: EstimatorState | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "z", _frozen(self.z, "z"))
        if self.estimator is not None and not isinstance(self.estimator, EstimatorState):
            raise ControllerError(
                f"controller state estimator must be an EstimatorState or None, got "
                f"{type(self.estimator).__name__}"
            )
        if self.P_hat is not None:
            object.__setattr__(self, "P_hat", _frozen(self.P_hat, "P_hat"))
        if (self.tau_sd_prev is None) != (self.tau_sd_dot_prev is None):
            raise ControllerError(
                "controller state needs both tau_sd_prev and tau_sd_dot_prev, or neither"
            )
        if self.tau_sd_prev is not None and self.tau_sd_dot_prev is not None:
            prev = _frozen(self.tau_sd_prev, "tau_sd_prev")
            dot = _frozen(self.tau_sd_dot_prev, "tau_sd_dot_prev")
            if prev.shape != dot.shape:
                raise ControllerError(
                    f"tau_sd_prev {prev.shape} and tau_sd_dot_prev {dot.shape} must have "
                    "one entry per joint each"
                )
            object.__setattr__(self, "tau_sd_prev", prev)
            object.__setattr__(self, "tau_sd_dot_prev", dot)

    @classmethod
    def initial(cls, kappa: int, P_hat: np.ndarray | None = None) -> ControllerState:
        """The state before the first tick: ``z = 0`` (kappa,), ``P_hat``, no differences."""
        return cls(np.zeros(int(kappa)), None if P_hat is None else np.array(P_hat, dtype=float))

    @classmethod
    def of_kernel(
        cls,
        z: np.ndarray,
        P_hat: np.ndarray | None,
        tau_sd_prev: np.ndarray | None,
        tau_sd_dot_prev: np.ndarray | None,
    ) -> ControllerState:
        """A state of read-only views of a kernel's memory block, unchecked (the hot path).

        The arrays must be read-only float64 1-D views (the compiled step's next-state
        block, :data:`flexjoint.native.schema.MEMORY`); no copy, no check.
        """
        state = object.__new__(cls)
        put = object.__setattr__
        put(state, "z", z)
        put(state, "P_hat", P_hat)
        put(state, "tau_sd_prev", tau_sd_prev)
        put(state, "tau_sd_dot_prev", tau_sd_dot_prev)
        put(state, "estimator", None)
        return state

    @property
    def has_differences(self) -> bool:
        """True once a tick has left its ``tau_sd`` and ``tau_sd'`` for the next one."""
        return self.tau_sd_prev is not None

    def replace(self, **changes: object) -> ControllerState:
        """A copy with ``changes`` (field name -> value), validated again."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


__all__ = ["ControllerState"]
