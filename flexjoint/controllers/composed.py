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

from flexjoint.controllers.base import Controller, ControlOutput, NativeLoopHandle, replaced
from flexjoint.controllers.native_step import NativeStep
from flexjoint.controllers.stages import MotionStage
from flexjoint.controllers.state import ControllerState
from flexjoint.controllers.trajectories import Trajectory
from flexjoint.native.schema import MEMORY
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
            res = self._compiled_tick(measurement, state)
            if res is not None:
                return res
            # dPsi/dq^2 singular: the Python step raises its SingularConstraintError
            # or, at the edge of the test, computes what Python computes
        return self._step_python(measurement, state)

    def _compiled_tick(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState] | None:
        """The compiled step of one tick, or None where the kernel finds ``dPsi/dq^2`` singular."""
        assert self._native is not None
        return self._native.step(measurement, state)

    @abstractmethod
    def _step_python(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState]:
        """The reference step in Python (the native one reproduces it)."""

    def native_loop_reason(self, n: int, kappa: int, sensors: bool = False) -> str | None:
        """None when the kernel runs every tick (see :meth:`Controller.native_loop_reason`).

        It needs the compiled step, :meth:`step` and :meth:`tick` as defined here, a
        model of the plant's size and a reference the kernel evaluates.
        """
        if self._native is None:
            return f"{type(self).__name__} does not run a compiled step"
        patched = replaced(self, ComposedController, ("step", "tick"))
        if patched:
            return f"{', '.join(patched)} is replaced (Python runs it)"
        system = self.motion.system
        if (system.n, system.kappa) != (n, kappa):
            return "the controller's model and the plant differ in joints or constraint rows"
        return self._native.loop_reason()

    def native_loop_handle(self, times: np.ndarray) -> NativeLoopHandle:
        """The compiled step, ``lambda_d`` at ``times`` (N,) [s] and :attr:`state` as memory."""
        step = self._native
        assert step is not None  # native_loop_reason checked it
        kernel, dims, state = step.kernel, step.dims, self._state
        force = self.motion.reference.kernel_force()
        profile = None
        if isinstance(force, Trajectory):  # the values force(t) gives at the ticks
            profile = np.ascontiguousarray(force.positions(times))
        layout = MEMORY.layout(dims)
        memory = np.zeros(layout.width)
        memory[layout["z"]] = state.z
        if dims.r and state.P_hat is not None:
            memory[layout["P_hat"]] = state.P_hat
        if state.tau_sd_prev is not None and state.tau_sd_dot_prev is not None:
            memory[layout["tau_sd_prev"]] = state.tau_sd_prev
            memory[layout["tau_sd_dot_prev"]] = state.tau_sd_dot_prev
        return NativeLoopHandle(
            dims,
            kernel,
            rotor=step.rotor_feedback,
            lam_d=np.array(self.motion.reference.force(0.0), dtype=float),
            lam_profile=profile,
            memory=memory,
            has_differences=state.has_differences,
            adopt=self._adopt_memory,
        )

    def _adopt_memory(self, memory: np.ndarray, has_differences: bool) -> None:
        """:attr:`state` from a kernel's :data:`~flexjoint.native.schema.MEMORY` vector."""
        assert self._native is not None
        dims = self._native.dims
        layout = MEMORY.layout(dims)
        s = memory.copy()
        s.setflags(write=False)
        P = s[layout["P_hat"]] if dims.r else self._state.P_hat
        prev, d1 = None, None
        if dims.two_stage and has_differences:
            prev, d1 = s[layout["tau_sd_prev"]], s[layout["tau_sd_dot_prev"]]
        self._state = ControllerState.of_kernel(s[layout["z"]], P, prev, d1)

    def desired_configuration(self, t: float) -> np.ndarray:
        """``q_d = [q_d^1; sigma(q_d^1)]`` (n,) [rad] at t, eq. (10)."""
        return self.motion.reference.full_configuration(t)

    def desired_configurations(self, times: np.ndarray) -> np.ndarray:
        """``q_d`` (N, n) [rad] at each of ``times`` (N,) [s], in one batch."""
        return self.motion.reference.full_configurations(times)


__all__ = ["ComposedController"]
