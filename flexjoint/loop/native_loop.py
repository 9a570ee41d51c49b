"""The whole-run native loop behind :func:`~flexjoint.loop.simulation.simulate`'s ``loop`` option.

When nothing needs Python per tick, ``flexjoint._native_kernels``
(``cpp/bindings/run.hpp``) runs every tick of :func:`~flexjoint.loop.simulation.simulate` in
C++: the measurements (A1) of the compiled plant, the compiled controller tick, the logged
row and its divergence bounds, and the zero-order hold with the integration between ticks
(``"rk4"``, ``"rk8"`` or ``"dopri5"``). It writes into the arrays that ``simulate`` logs, so
the log, the divergence tick, signal and message, and a partial log are the ones of the
Python loop (tests/test_native_loop.py pins the two together). It applies
(:func:`loop_reason` is None) for a compiled plant and a compiled
:class:`~flexjoint.controllers.two_stage.TwoStageController` or
:class:`~flexjoint.controllers.rigid.RigidBaselineController` (or a
:class:`~flexjoint.controllers.base.ConstantTorque`) whose reference the kernel evaluates (a
:class:`~flexjoint.controllers.trajectories.Polynomial` or
:class:`~flexjoint.controllers.trajectories.Spline` under
a plain reference; ``lambda_d`` constant or a force trajectory, whose values at the ticks
Python evaluates before the run), without ``on_tick``. A progress bar is updated, and Ctrl-C
is seen, every :data:`CHECK_EVERY` ticks. Where the kernel finds ``dPsi/dq^2`` singular the
run goes on in the Python loop from that tick.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from flexjoint import native
from flexjoint.controllers.base import ConstantTorque, Controller
from flexjoint.controllers.composed import ComposedController
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.state import ControllerState
from flexjoint.controllers.trajectories import Polynomial, Spline
from flexjoint.exceptions import FlexJointError
from flexjoint.native.errors import NativeUnavailableError
from flexjoint.plant.integrators import (
    ATOL,
    DOPRI5_MAX_STEPS,
    RK8_A,
    RK8_B,
    RTOL,
    dopri5_limit_error,
    fixed_steps,
)
from flexjoint.plant.plant import _RK45, FD_STEP, Plant
from flexjoint.sensors.stage import NativePipeline, SensorStage

#: Values of ``simulate(loop=...)``.
LOOPS: tuple[str, ...] = ("auto", "native", "python")
#: The integrators the native loop runs (those of :meth:`Plant.advance`'s kernel).
NATIVE_INTEGRATORS: tuple[str, ...] = ("rk4", "rk8", "dopri5")
#: The kernel's integrator codes (run.hpp, NativeRun) and the tableau (A, B) each one reads.
_METHOD = {"rk4": 0, "dopri5": 1, "rk8": 2}
#: Ticks between two checks for Ctrl-C (and two progress-bar updates) in the native loop.
CHECK_EVERY = 200


#: The methods the native loop stands in for, as defined (a replaced one keeps the Python loop).
_PLANT_METHODS = {m: getattr(Plant, m) for m in ("_measure_and_psi", "advance", "applied_torque")}
_STEP_METHODS = {m: getattr(ComposedController, m) for m in ("step", "tick")}
_CONSTANT_STEP = ConstantTorque.step


def run_module() -> Any:
    """``flexjoint._native_kernels``, or None if it was not built."""
    return native.loader.kernels_module()


def loop_reason(
    plant: Plant,
    controller: Any,
    on_tick: Any = None,
    integrator: str = "rk4",
    sensors: Any = None,
) -> str | None:
    """Why ``simulate`` cannot run this plant and controller in the native loop (None: it can)."""
    if run_module() is None:
        return str(native.loader.unavailable_reason())
    if on_tick is not None:
        return "on_tick is a Python callback at every tick"
    if integrator not in NATIVE_INTEGRATORS:
        return f"integrator {integrator!r} runs in Python (the kernel has {NATIVE_INTEGRATORS})"
    if type(plant) is not Plant or plant.backend != "native":
        return f"the plant runs in Python (backend {plant.backend!r}, {type(plant).__name__})"
    constant = type(controller) is ConstantTorque
    if sensors is not None:
        if native.loader.sensors_module() is None:
            return "sensors need flexjoint._native_sensors in the native loop; it is not built"
        if plant.layout.mixed or constant:
            return "sensors on an arm with rigid joints or under a ConstantTorque run in Python"
    estimator = getattr(controller, "estimator", None)
    if estimator is not None:
        return f"the {estimator.name} estimator runs in Python only (no compiled estimation stage)"
    if not constant and (not isinstance(controller, ComposedController) or not controller.native):
        return f"{type(controller).__name__} does not run a compiled step"
    patched = [f"Plant.{m}" for m, f in _PLANT_METHODS.items() if _replaced(plant, m, f)]
    steps = {"step": _CONSTANT_STEP} if constant else _STEP_METHODS
    patched += [
        f"{type(controller).__name__}.{m}" for m, f in steps.items() if _replaced(controller, m, f)
    ]
    if patched:
        return f"{', '.join(patched)} is replaced (Python runs it)"
    if constant:
        if controller.u.shape != (plant.n,) or controller.kappa != plant.kappa:
            return "the ConstantTorque does not fit the plant (the Python loop says how)"
        return None
    system = controller.motion.system
    if (system.n, system.kappa) != (plant.n, plant.kappa):
        return "the controller's model and the plant differ in joints or constraint rows"
    ref = controller.motion.reference
    plain = type(ref).motion is ConstrainedReference.motion
    if not (plain and type(ref.trajectory) in (Polynomial, Spline)):
        return (
            f"the reference ({type(ref).__name__} of a {type(ref.trajectory).__name__}) is "
            "evaluated in Python (the kernel has a plain Polynomial or Spline)"
        )
    if type(ref).force is not ConstrainedReference.force or ref._lam_fn is not None:
        return "lambda_d is a Python function of t (a force trajectory or constant runs natively)"
    return None


def _replaced(obj: Any, name: str, original: Any) -> bool:
    """True when ``obj.name`` is not ``original`` (set on the object, a subclass or the class)."""
    return name in vars(obj) or getattr(type(obj), name, None) is not original


def choose(
    plant: Plant,
    controller: Any,
    loop: str,
    on_tick: Any,
    integrator: str = "rk4",
    sensors: Any = None,
) -> str | None:
    """The reason the Python loop runs (None: the native loop runs) for ``loop``.

    Raises
    ------
    FlexJointError
        ``loop`` is not one of :data:`LOOPS`.
    NativeUnavailableError
        ``loop="native"`` and the native loop does not apply (the message says why).
    """
    if loop not in LOOPS:
        raise FlexJointError(f"unknown loop {loop!r}; use one of {LOOPS}")
    if loop == "python":
        return "loop='python'"
    reason = loop_reason(plant, controller, on_tick, integrator, sensors)
    if reason is not None and loop == "native":
        raise NativeUnavailableError(f"the native loop does not apply: {reason}; use loop='auto'")
    return reason


class NativeLoop:
    """One run of ``flexjoint._native_kernels`` over the arrays of ``simulate``.

    Parameters
    ----------
    plant, controller
        As :func:`loop_reason` accepts them (the controller reset for this run).
    integrator, max_step
        ``"rk4"`` or ``"rk8"`` (steps of at most ``max_step`` [s]) or ``"dopri5"``, between ticks
        ``controller.period`` [s] apart.
    limit_row
        The bound of each entry of a logged row (width,).
    N
        Ticks of the run.
    sensing
        The run's sensors (their compiled pipeline), or None: the controller gets the readings
        the kernel's copy of the pipeline makes, written into ``sensing.table``; after the run
        the stage's pipeline carries on from the kernel's state.
    """

    def __init__(
        self,
        plant: Plant,
        controller: Controller,
        integrator: str,
        max_step: float,
        limit_row: np.ndarray,
        N: int,
        sensing: SensorStage | None = None,
    ) -> None:
        period, n, k = float(controller.period), plant.n, plant.kappa
        self.controller, self.plant, self.n, self.k = controller, plant._native, n, k
        self.kernel: Any = None
        self.constant = isinstance(controller, ConstantTorque)
        two = adaptive = robust = rotor = False  # rotor: the kernel reads q_m, q_m' as "q"
        r, du, lam_d, u_const = 0, 0, np.zeros(k), np.zeros(0)
        #: lambda_d at each tick (N, kappa) of a force trajectory, None for a constant one
        self._lam_profile: np.ndarray | None = None
        if isinstance(controller, ConstantTorque):
            u_const = np.array(controller.u, dtype=float)
        else:
            assert isinstance(controller, ComposedController)  # loop_reason checked it
            step = controller._native
            assert step is not None  # loop_reason checked it
            ref = controller.motion.reference
            if ref is not step._reference or ref.trajectory is not step._trajectory:
                step._configure_reference()
            self.kernel, r, lam_d = step._kernel, int(step._kernel.parameters), ref.force(0.0)
            if ref._lam_traj is not None:  # the values ref.force(t) gives at the ticks
                times = np.arange(N) * period
                self._lam_profile = np.ascontiguousarray(ref._lam_traj.positions(times))
            two, adaptive, robust = step.two_stage, step.adaptive, step.robust
            du = step._du.stop - step._du.start
            rotor = step.rotor_feedback
        self.r = r
        steps = fixed_steps(period, max_step)
        A, B, E = _RK45
        if integrator == "rk8":
            A, B = RK8_A, RK8_B
        self._run = run_module().Run(
            period,
            _METHOD[integrator],
            period / steps,
            steps,
            A,
            B,
            E,
            RTOL,
            ATOL,
            DOPRI5_MAX_STEPS,
            rotor,
            np.ascontiguousarray(limit_row, dtype=float),
            np.array(lam_d, dtype=float),
            self._lam_profile is not None,
            u_const,
            CHECK_EVERY,
        )
        # with sensors: the stage's pipeline (it carries on after the run) and readings table
        self._pipeline: NativePipeline | None = None
        self._readings = np.zeros((1, 1))  # (a dummy without sensors)
        if sensing is not None:
            assert isinstance(sensing.pipeline, NativePipeline)  # loop_reason checked it
            self._pipeline, self._readings = sensing.pipeline, sensing.table
            lanes = sensing.lanes
            self._run.set_sensors(lanes.seed, **lanes.arrays(), fd_step=FD_STEP)
        # the extras of NativeStep.step, in its order: (name, width); columns z, d1, d2, du, P
        names = [] if self.constant else [("z", k)]
        if two:
            names += [("tau_sd_dot", n), ("tau_sd_ddot", n), ("delta_u", du)]
        if adaptive:
            names.append(("P_hat", r))
        self._columns: dict[str, tuple[int, int]] = {}
        at = 0
        for name, width in names:
            self._columns[name] = (at, at + width)
            at += width
        order = ["delta_u", "z", "tau_sd_dot", "tau_sd_ddot", "P_hat"] if two else ["z"]
        self._order = [s for s in order if s in self._columns and (s != "delta_u" or robust)]
        self.extras = np.zeros((N, max(at, 1)))  # (a column more than needed for none)
        self.state = np.zeros(k + r + 2 * n)
        self.counters = np.zeros(3, dtype=np.int64)
        if isinstance(controller, ComposedController):
            state = controller.state
            self.state[:k] = state.z
            if adaptive and state.P_hat is not None:
                self.state[k : k + r] = state.P_hat
            if state.tau_sd_prev is not None and state.tau_sd_dot_prev is not None:
                self.state[k + r : k + r + n] = state.tau_sd_prev
                self.state[k + r + n :] = state.tau_sd_dot_prev
            self.counters[1] = int(state.has_differences)
        self._two, self._adaptive, self.N, self.period = two, adaptive, N, period
        module = run_module()
        self.DIVERGED, self.NONFINITE = int(module.DIVERGED), int(module.NONFINITE)
        self._singular, self._dopri5 = int(module.SINGULAR), int(module.DOPRI5)

    @property
    def done(self) -> int:
        """Ticks complete (rows logged)."""
        return int(self.counters[0])

    @property
    def time(self) -> float:
        """Time [s] of the last tick complete (0 before the first)."""
        return (self.done - 1) * self.period if self.done else 0.0

    def rows(self, pending: list[int], extras: dict[str, np.ndarray]) -> int:
        """:attr:`done`, with ``simulate``'s ``pending`` ticks (no q_des yet) and extras set.

        Like the Python loop, the extras exist once a tick has passed its bounds.
        """
        pending[:] = [] if self.constant else range(self.done)
        if self.done:
            extras.update(self.extras_arrays())
        return self.done

    def check(self, meta: dict[str, Any]) -> None:
        """Raise the error of a dopri5 run that hit its step limit; note a hand-over to Python.

        Raises
        ------
        SimulationError
            dopri5 took more than :data:`~flexjoint.plant.integrators.DOPRI5_MAX_STEPS` steps in one
            period (the error of :meth:`~flexjoint.plant.plant.Plant.advance`).
        """
        if self.status == self._dopri5:
            raise dopri5_limit_error(self.period)
        if self.status == self._singular:
            meta["loop"] = f"native to tick {self.done}, then python (dPsi/dq^2 singular)"

    @property
    def status(self) -> int:
        """What stopped the run: the module's COMPLETED, SINGULAR, DIVERGED, NONFINITE, DOPRI5."""
        return int(self.counters[2])

    def run(
        self,
        x: np.ndarray,
        u: np.ndarray,
        table: np.ndarray,
        tau_sd: np.ndarray,
        lam_des: np.ndarray,
        q_des: np.ndarray,
        callback: Callable[[float], None] | None,
    ) -> int:
        """All ticks from ``x`` (2 n + 2 n_f,) and ``u`` (n,) (both advanced in place); the status.

        The controller's state follows the run, also when it raises (Ctrl-C).
        """
        if self._lam_profile is not None:  # the kernel reads lambda_d(t_i) from row i
            lam_des[: self.N, : self.k] = self._lam_profile
        try:
            self._run.run(
                self.plant,
                self.kernel,
                x,
                u,
                self.state,
                self.counters,
                table,
                tau_sd,
                lam_des if self.k else np.zeros((self.N, 1)),
                q_des,
                self.extras,
                self._readings,
                0,
                self.N,
                callback,
            )
        finally:
            self._sync_controller()
            if self._pipeline is not None:  # a tick handed to Python reads on from here
                self._pipeline._kernel.set_state(self._run.sensor_state())
        return self.status

    def extras_arrays(self) -> dict[str, np.ndarray]:
        """The logged extras (N, m) each, in the order of the compiled controller step."""
        return {name: self.extras[:, slice(*self._columns[name])].copy() for name in self._order}

    def _sync_controller(self) -> None:
        ctrl = self.controller
        if not isinstance(ctrl, ComposedController):  # a ConstantTorque has no state
            return
        n, k, r = self.n, self.k, self.r
        s = self.state.copy()
        s.setflags(write=False)
        old = ctrl.state
        P = s[k : k + r] if self._adaptive else old.P_hat
        prev, d1 = (None, None)
        if self._two and self.counters[1]:
            prev, d1 = s[k + r : k + r + n], s[k + r + n :]
        ctrl._state = ControllerState._of_kernel(s[:k], P, prev, d1)


__all__ = [
    "CHECK_EVERY",
    "LOOPS",
    "NATIVE_INTEGRATORS",
    "NativeLoop",
    "choose",
    "loop_reason",
    "run_module",
]
