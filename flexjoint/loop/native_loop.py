"""The whole-run native loop behind :func:`~flexjoint.loop.simulation.simulate`'s ``loop`` option.

When nothing needs Python per tick, ``flexjoint._native_kernels``
(``cpp/bindings/run.hpp``) runs every tick of :func:`~flexjoint.loop.simulation.simulate` in
C++: the measurements (A1) of the compiled plant, the compiled controller tick, the logged
row and its divergence bounds, and the zero-order hold with the integration between ticks
(``"rk4"``, ``"rk8"`` or ``"dopri5"``). It writes into the arrays of the run's
:class:`~flexjoint.loop.recorder.Recorder`, so the log, the divergence tick, signal and
message, and a partial log are the ones of the Python loop (tests/test_native_loop.py pins
the two together).

It is fed by public handles only: the plant's compiled kernel (``Plant.kernel``) and the
controller's :class:`~flexjoint.controllers.base.NativeLoopHandle`; whether it applies is
what the objects declare (``Plant.native_loop_reason``, ``Controller.native_loop_reason``),
with ``on_tick``, the integrator and the sensors (:func:`loop_reason`). A progress bar is
updated, and Ctrl-C is seen, every :data:`CHECK_EVERY` ticks. Where the kernel finds
``dPsi/dq^2`` singular the run goes on in the Python loop from that tick.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint import native
from flexjoint.controllers.base import Controller
from flexjoint.loop.options import LOOPS, SimulationOptions
from flexjoint.loop.recorder import Recorder
from flexjoint.loop.ticks import LoopState, Outcome, nonfinite
from flexjoint.native.errors import NativeUnavailableError
from flexjoint.native.schema import COUNTERS, EXTRAS, MEMORY, SENSOR_LANES, Dims, Layout, bound
from flexjoint.plant.integrators import KERNEL_METHODS, KernelIntegrator, dopri5_limit_error
from flexjoint.plant.plant import FD_STEP, Plant
from flexjoint.sensors.stage import NativePipeline, SensorStage

#: The integrators the native loop runs (those of :meth:`Plant.advance`'s kernel).
NATIVE_INTEGRATORS: tuple[str, ...] = tuple(KERNEL_METHODS)
#: Ticks between two checks for Ctrl-C (and two progress-bar updates) in the native loop.
CHECK_EVERY = 200


def run_module() -> Any:
    """``flexjoint._native_kernels``, or None if it was not built."""
    return native.loader.kernels_module()


def loop_reason(
    plant: Plant,
    controller: Any,
    on_tick: Any = None,
    integrator: str = "auto",
    sensors: Any = None,
) -> str | None:
    """Why ``simulate`` cannot run this plant and controller in the native loop (None: it can).

    ``"auto"`` always chooses an integrator the kernel runs (rk8, rk4 or dopri5).
    """
    if run_module() is None:
        return str(native.loader.unavailable_reason())
    if on_tick is not None:
        return "on_tick is a Python callback at every tick"
    if integrator != "auto" and integrator not in NATIVE_INTEGRATORS:
        return f"integrator {integrator!r} runs in Python (the kernel has {NATIVE_INTEGRATORS})"
    reason = plant.native_loop_reason()
    if reason is not None:
        return reason
    if sensors is not None:
        if native.loader.sensors_module() is None:
            return "sensors need flexjoint._native_sensors in the native loop; it is not built"
        if plant.layout.mixed:
            return "sensors on an arm with rigid joints run in Python"
    if not isinstance(controller, Controller):
        return f"{type(controller).__name__} does not run a compiled step"
    return controller.native_loop_reason(plant.n, plant.kappa, sensors is not None)


def choose(plant: Plant, controller: Any, options: SimulationOptions) -> str | None:
    """The reason the Python loop runs (None: the native loop runs) for ``options.loop``.

    Raises
    ------
    NativeUnavailableError
        ``loop="native"`` and the native loop does not apply (the message says why).
    """
    if options.loop == "python":
        return "loop='python'"
    reason = loop_reason(plant, controller, options.on_tick, options.integrator, options.sensors)
    if reason is not None and options.loop == "native":
        raise NativeUnavailableError(f"the native loop does not apply: {reason}; use loop='auto'")
    return reason


class NativeLoop:
    """The ticks of one run in ``flexjoint._native_kernels`` (a :class:`~.ticks.TickLoop`).

    Parameters
    ----------
    plant, controller
        As :func:`loop_reason` accepts them (the controller reset for this run).
    options
        The run's integrator and ``max_step`` [s].
    record
        The run's arrays (the native loop writes into them).
    sensing
        The run's sensors (their compiled pipeline), or None: the controller gets the readings
        the kernel's copy of the pipeline makes, written into ``sensing.table``; after the run
        the stage's pipeline carries on from the kernel's state.
    """

    def __init__(
        self,
        plant: Plant,
        controller: Controller,
        options: SimulationOptions,
        record: Recorder,
        sensing: SensorStage | None = None,
    ) -> None:
        period, n, k, N = record.period, plant.n, plant.kappa, record.N
        self.plant, self.n, self.k, self.N, self.period = plant.kernel, n, k, N, period
        self.handle = controller.native_loop_handle(record.t)
        dims: Dims = self.handle.dims
        self.constant = self.handle.kernel is None
        # the compiled step's extras (a constant input has none)
        self.extras_layout = Layout("extras", {}, 0) if self.constant else EXTRAS.layout(dims)
        module = run_module()
        integ = KernelIntegrator.of(
            options.integrator, period, options.step, options.rtol, options.atol
        )
        settings = bound(
            module.RunSettings,
            period=period,
            integrator=integ.to_native(module),
            rotor=self.handle.rotor,
            limits=np.ascontiguousarray(record.limit_row, dtype=float),
            lam_d=np.array(self.handle.lam_d, dtype=float),
            lam_profile=self.handle.lam_profile is not None,
            u_const=np.array(self.handle.u_const, dtype=float),
            check_every=CHECK_EVERY,
        )
        self.counted = COUNTERS.layout(Dims(0))
        lanes_layout = SENSOR_LANES.layout(dims) if sensing is not None else Layout("lanes", {}, 0)
        layouts = bound(
            module.RunLayouts,
            **{
                name: layout.to_native(module)
                for name, layout in (
                    ("row", record.layout),
                    ("extras", self.extras_layout),
                    ("memory", MEMORY.layout(dims)),
                    ("counters", self.counted),
                    ("lanes", lanes_layout),
                )
            },
        )
        self._run = module.Run(settings, layouts)
        # with sensors: the stage's pipeline (it carries on after the run) and readings table
        self._pipeline: NativePipeline | None = None
        self._readings = np.zeros((1, 1))  # (a dummy without sensors)
        if sensing is not None:
            assert isinstance(sensing.pipeline, NativePipeline)  # loop_reason checked it
            self._pipeline, self._readings = sensing.pipeline, sensing.table
            lanes = sensing.lanes
            self._run.set_sensors(
                bound(module.SensorSettings, seed=lanes.seed, **lanes.arrays(), fd_step=FD_STEP)
            )
        self.extras = np.zeros((N, max(self.extras_layout.width, 1)))  # a column for none
        self.memory = np.array(self.handle.memory, dtype=float)
        self.counters = np.zeros(self.counted.width, dtype=np.int64)
        self.counters[self.counted["has_differences"]] = int(self.handle.has_differences)
        self.statuses = {
            int(module.COMPLETED): "completed",
            int(module.SINGULAR): "singular",
            int(module.DIVERGED): "diverged",
            int(module.NONFINITE): "nonfinite",
            int(module.DOPRI5): "dopri5",
        }

    @property
    def done(self) -> int:
        """Ticks complete (rows logged)."""
        return int(self.counters[self.counted["done"]][0])

    @property
    def status(self) -> str:
        """What stopped the run: completed, singular, diverged, nonfinite or dopri5."""
        return self.statuses[int(self.counters[self.counted["status"]][0])]

    def run(self, state: LoopState, record: Recorder) -> Outcome:
        """All ticks from ``state`` (advanced in place) into ``record`` (a TickLoop's run).

        The controller's state and ``record`` follow the run, also when it raises (Ctrl-C).

        Raises
        ------
        SimulationError
            dopri5 took more than :data:`~flexjoint.plant.integrators.DOPRI5_MAX_STEPS` steps in one
            period (the error of :meth:`~flexjoint.plant.plant.Plant.advance`).
        """
        if self.handle.lam_profile is not None:  # the kernel reads lambda_d(t_i) from row i
            record.lam_des[: self.N, : self.k] = self.handle.lam_profile
        bar = record.bar
        try:
            arrays = {
                "x": state.x,
                "u": state.u,
                "memory": self.memory,
                "counters": self.counters,
                "table": record.table,
                "tau_sd": record.tau_sd,
                "lam_des": record.lam_des if self.k else np.zeros((self.N, 1)),
                "q_des": record.q_des,
                "extras": self.extras,
                "readings": self._readings,
            }
            callback = bar.update if bar.enabled else None
            self._run.run(self.plant, self.handle.kernel, arrays, record.done, self.N, callback)
        finally:
            self._hand_back(record)
        status, done = self.status, self.done
        if status == "diverged":
            return Outcome("diverged", done, done * self.period, *record.violation(done))
        if status == "nonfinite":
            return nonfinite(done, self.period)
        if status == "dopri5":
            raise dopri5_limit_error(self.period)
        if status == "singular":
            record.meta["loop"] = f"native to tick {done}, then python (dPsi/dq^2 singular)"
            return Outcome("handover")
        return Outcome("completed")

    def _hand_back(self, record: Recorder) -> None:
        """The controller's state, the sensors' and ``record``'s from where the kernel stopped."""
        if self.handle.adopt is not None:
            self.handle.adopt(self.memory, bool(self.counters[self.counted["has_differences"]][0]))
        if self._pipeline is not None:  # a tick handed to Python reads on from here
            self._pipeline.set_state(self._run.sensor_state())
        done = self.done
        if done <= record.done:
            return
        record.pending[:] = [] if self.constant else range(done)
        record.extras.update(
            {name: self.extras[:, s].copy() for name, s in self.extras_layout.slices()}
        )
        record.done, record.time = done, (done - 1) * self.period


__all__ = [
    "CHECK_EVERY",
    "LOOPS",
    "NATIVE_INTEGRATORS",
    "NativeLoop",
    "choose",
    "loop_reason",
    "run_module",
]
