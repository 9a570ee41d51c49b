"""What the composed controllers share: one state, one tick on either backend.

:class:`ComposedController` is the base of
:class:`~flexjoint.controllers.two_stage.TwoStageController` and
:class:`~flexjoint.controllers.rigid.RigidBaselineController`. It owns the
:class:`~flexjoint.controllers.state.ControllerState` and runs each tick as
``(measurement, state) -> (output, next state)``: the compiled step where it
applies, else (or where the kernel finds ``dPsi/dq^2`` singular) the Python one.
"""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from flexjoint.controllers.base import Controller, ControlOutput
from flexjoint.controllers.native_step import NativeStep
from flexjoint.controllers.stages import MotionStage
from flexjoint.controllers.state import ControllerState
from flexjoint.plant.measurement import Measurement


class ComposedController(Controller):
    """A controller built around a motion stage, with an explicit state (subclasses set it up).

    Attributes
    ----------
    motion
        The :class:`~flexjoint.controllers.stages.MotionStage`.
    """

    motion: MotionStage
    _native: NativeStep | None
    _state: ControllerState

    @property
    def native(self) -> bool:
        """True when :meth:`step` runs the compiled kernel."""
        return self._native is not None

    @property
    def state(self) -> ControllerState:
        """The controller state that the next :meth:`step` starts from (read-only)."""
        return self._state

    def _restart(self) -> None:
        """Restart the motion stage, the state (``z = 0``, the initial ``P_hat``) and the kernel."""
        self.motion.reset()
        self._state = ControllerState.initial(
            self.motion.system.kappa, self.motion.initial_parameters()
        )
        if self._native is not None:
            self._native.build()

    def step(self, measurement: Measurement) -> ControlOutput:
        """One control tick from :attr:`state`; :attr:`state` becomes the next one."""
        out, self._state = self.tick(measurement, self._state)
        return out

    def tick(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState]:
        """One tick from ``state`` on this controller's backend: the output and the next state.

        Leaves :attr:`state` alone (:meth:`step` is ``tick`` on :attr:`state`).
        """
        if self._native is not None:
            res = self._native.step(measurement, state)
            if res is not None:
                return res
            # dPsi/dq^2 singular: the Python step raises its SingularConstraintError
            # or, at the edge of the test, computes what Python computes
        return self._step_python(measurement, state)

    @abstractmethod
    def _step_python(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState]:
        """The reference step in Python (the native one reproduces it)."""

    def desired_configuration(self, t: float) -> np.ndarray:
        """``q_d = [q_d^1; sigma(q_d^1)]`` (n,) [rad] at t, eq. (10)."""
        return self.motion.reference.full_configuration(t)

    def desired_configurations(self, times: np.ndarray) -> np.ndarray:
        """``q_d`` (N, n) [rad] at each of ``times`` (N,) [s], in one batch."""
        return self.motion.reference.full_configurations(times)


__all__ = ["ComposedController"]
