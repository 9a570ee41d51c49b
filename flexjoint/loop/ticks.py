"""The loops of :func:`~flexjoint.loop.simulation.simulate`: one protocol, two implementations.

A :class:`TickLoop` runs the ticks of a run from the recorder's ``done``
on, from the plant state and held input of a
:class:`LoopState` (both advanced in place), writing each tick into the
:class:`~flexjoint.loop.recorder.Recorder`, and returns an :class:`Outcome`. The
:class:`PythonLoop` (here) is the reference; :class:`~flexjoint.loop.native_loop.NativeLoop`
runs the same ticks in C++ and may hand the rest of the run back (``"handover"``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from flexjoint.controllers.base import Controller
from flexjoint.exceptions import SimulationError
from flexjoint.loop.checks import check_output_shapes
from flexjoint.loop.options import SimulationOptions
from flexjoint.loop.recorder import Recorder
from flexjoint.plant.plant import Plant
from flexjoint.sensors.stage import SensorStage


@dataclass
class LoopState:
    """The plant state ``x`` (2 n + 2 n_f,) and the held input ``u`` (n,) [N m] of a run."""

    x: np.ndarray
    u: np.ndarray


@dataclass(frozen=True)
class Outcome:
    """How a loop ended.

    Attributes
    ----------
    kind
        ``"completed"`` (every tick), ``"handover"`` (the next loop goes on from
        ``Recorder.done``) or ``"diverged"``.
    row, time, signal, detail
        A divergence: the rows kept, its time [s], the signal and the message.
    """

    kind: str
    row: int = 0
    time: float = 0.0
    signal: str = ""
    detail: str = ""


def nonfinite(row: int, period: float) -> Outcome:
    """The divergence of a state that became non-finite in the advance before tick ``row``."""
    return Outcome("diverged", row, row * period, "state", "the plant state became non-finite")


class TickLoop(Protocol):
    """What both loops implement."""

    def run(self, state: LoopState, record: Recorder) -> Outcome:
        """The ticks from ``record.done`` on; ``record.done`` and ``record.time`` kept current."""


class PythonLoop:
    """Every tick in Python: measure, (sensors,) control, log and check, advance.

    Parameters
    ----------
    plant, controller
        The run's objects (the controller reset for it).
    options
        The run's settings (integrator, ``on_tick``).
    sensing
        The run's sensors, or None.
    """

    def __init__(
        self,
        plant: Plant,
        controller: Controller,
        options: SimulationOptions,
        sensing: SensorStage | None,
    ) -> None:
        self.plant, self.controller, self.options, self.sensing = (
            plant,
            controller,
            options,
            sensing,
        )

    def run(self, state: LoopState, record: Recorder) -> Outcome:
        """The ticks from ``record.done`` to the end (see :class:`TickLoop`)."""
        plant, ctrl, opts, sensing = self.plant, self.controller, self.options, self.sensing
        n, k, N, period = plant.n, plant.kappa, record.N, record.period
        rotor, layout, mixed = ctrl.uses_rotor_angles, plant.layout, plant.layout.mixed
        measure, step, advance = plant.measure_and_psi, ctrl.step, plant.advance
        x, u = state.x, state.u
        for i in range(record.done, N):
            t = record.time = i * period
            meas, psi = measure(t, x, u, rotor)
            out = step(meas if sensing is None else sensing.apply(i, x, meas))
            u = np.asarray(out.u, dtype=float)
            if u.shape != (n,):
                raise SimulationError(
                    f"{type(ctrl).__name__}.step returned u of shape {u.shape}; the plant "
                    f"has {n} joints and needs shape ({n},)"
                )
            if i == 0:
                check_output_shapes(out, n, k, type(ctrl).__name__)
            if mixed:  # the log keeps the (4 n,) layout (docs/rigid_joints.md)
                xs, ts = layout.full_state(x), plant.joint_torque(x, u)  # clipped, less friction
            else:
                xs, ts = x, meas.tau_s
            row = {"q": xs[:n], "dq": xs[n : 2 * n], "qm": xs[2 * n : 3 * n], "dqm": xs[3 * n :]}
            row.update(tau_s=ts, lam=meas.lam, u=u, psi=psi, drift=np.max(np.abs(psi), initial=0))
            if not record.write(i, row, out):
                return Outcome("diverged", i, t, *record.violation(i))
            if opts.on_tick is not None:
                opts.on_tick(t, x, out)
            record.bar.update(t)
            if i == N - 1:
                break
            x = advance(
                x,
                u,
                period,
                method=opts.integrator,
                max_step=opts.step,
                rtol=opts.rtol,
                atol=opts.atol,
            )
            if not np.isfinite(x).all():
                return nonfinite(i + 1, period)
        state.x, state.u = x, u
        return Outcome("completed")


__all__ = ["LoopState", "Outcome", "PythonLoop", "TickLoop", "nonfinite"]
