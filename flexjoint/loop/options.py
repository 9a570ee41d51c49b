"""The settings of one :func:`~flexjoint.loop.simulation.simulate` run: one validated value."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from flexjoint.controllers.base import ControlOutput
from flexjoint.exceptions import FlexJointError, SimulationError
from flexjoint.loop.checks import START_TOLERANCE, check_settings, number, tolerance
from flexjoint.native.schema import ROW
from flexjoint.plant.integrator_choice import (
    FALLBACK_ATOL,
    FALLBACK_RTOL,
    IntegratorChoice,
    choose_integrator,
)
from flexjoint.plant.integrators import ATOL, RTOL
from flexjoint.sensors import Sensors

#: Default divergence bounds (max absolute value) per signal.
DEFAULT_BOUNDS: dict[str, float] = {"dq": 1e3, "dqm": 1e4, "tau_s": 1e5, "lam": 1e8}
#: The signals a bound may name: the fields of the logged row (flexjoint.native.schema.ROW).
BOUND_SIGNALS: tuple[str, ...] = ROW.names
#: Values of ``loop``.
LOOPS: tuple[str, ...] = ("auto", "native", "python")

TickCallback = Callable[[float, np.ndarray, ControlOutput], None]


@dataclass(frozen=True)
class SimulationOptions:
    """How :func:`~flexjoint.loop.simulation.simulate` runs; checked when built.

    Attributes
    ----------
    integrator, max_step
        ``"auto"`` (the default: chosen for the plant by measured accuracy per cost,
        :func:`~flexjoint.plant.integrator_choice.choose_integrator`, docs/integrators.md;
        a ``max_step`` then caps its step), ``"rk4"`` or ``"rk8"`` with steps of at most
        ``max_step`` [s] (at most the control period; None: 1e-4 s for rk4, the period
        for rk8), ``"adaptive"`` or ``"dopri5"``, between ticks (the torque held).
    rtol, atol
        The adaptive methods' relative and absolute tolerances (finite, > 0; the error
        norm of each step is ``|e_i| / (atol + rtol |x_i|)``, SciPy's); the fixed-step
        methods ignore them.
    bounds
        ``{signal: max |value|}`` that stop the run as diverged, merged over
        :data:`DEFAULT_BOUNDS` into :attr:`limits`. Signals: :data:`BOUND_SIGNALS`.
    progress
        Show a progress bar (None: when stderr is a terminal).
    metadata
        Added to the log's metadata (scenario, settings ...).
    on_tick
        Called as ``on_tick(t, x, output)`` after each tick (e.g. a live viewer).
    raise_on_divergence
        True: a divergence raises :class:`~flexjoint.exceptions.DivergenceError` (its
        ``log`` holds the run so far); False: the truncated log is returned with
        ``metadata["status"] == "diverged"``.
    start_tolerance
        Largest ``|Psi(q0)|_inf`` accepted (units of Phi) and, relative to
        ``max(1, |q0'|_inf)``, largest ``|J_c q0'|_inf``.
    project_start
        Project a start off the constraint onto it instead of refusing it (``q0`` by
        ``ConstrainedRobot.project``, ``q0' = L(q0) q0'^1``; rotors kept); the log's
        ``metadata["start_projected"]`` records the residuals before.
    sensors
        What the controller's sensors read (:class:`~flexjoint.sensors.Sensors`,
        docs/sensors.md); None: the exact A1 signals. The log keeps the truth and the
        readings in ``meas_q``, ``meas_dq``, ... (N, .).
    loop
        ``"auto"`` (every tick in compiled code where :mod:`flexjoint.loop.native_loop`
        applies, else in Python), ``"native"`` (that, or
        :class:`~flexjoint.native.errors.NativeUnavailableError` saying why) or ``"python"``.

    Raises
    ------
    SimulationError
        A setting of the wrong kind or out of range (the message names it and the fix).
    FlexJointError
        An unknown ``loop``.
    """

    integrator: str = "auto"
    max_step: float | None = None
    rtol: float = RTOL
    atol: float = ATOL
    bounds: Mapping[str, float] | None = None
    progress: bool | None = None
    metadata: Mapping[str, Any] | None = None
    on_tick: TickCallback | None = None
    raise_on_divergence: bool = True
    start_tolerance: float = START_TOLERANCE
    project_start: bool = False
    sensors: Sensors | None = None
    loop: str = "auto"
    limits: dict[str, float] = field(init=False, repr=False, compare=False)
    choice: IntegratorChoice | None = field(init=False, default=None, compare=False)

    def __post_init__(self) -> None:
        step, tol = check_settings(self.integrator, self.max_step, self.start_tolerance)
        object.__setattr__(self, "max_step", step)
        object.__setattr__(self, "start_tolerance", tol)
        object.__setattr__(self, "rtol", tolerance(self.rtol, "rtol"))
        object.__setattr__(self, "atol", tolerance(self.atol, "atol"))
        if self.bounds is not None and not isinstance(self.bounds, Mapping):
            raise SimulationError(
                f"bounds must be a {{signal: max |value|}} mapping, got {self.bounds!r}"
            )
        if self.metadata is not None and not isinstance(self.metadata, Mapping):
            raise SimulationError(
                f"metadata must be a mapping (e.g. a dict), got {self.metadata!r}"
            )
        if self.on_tick is not None and not callable(self.on_tick):
            raise SimulationError(
                f"on_tick must be callable as on_tick(t, x, output), got {self.on_tick!r}"
            )
        if self.loop not in LOOPS:
            raise FlexJointError(f"unknown loop {self.loop!r}; use one of {LOOPS}")
        limits = dict(DEFAULT_BOUNDS)
        for name, bound in (self.bounds or {}).items():
            if name not in BOUND_SIGNALS:
                raise SimulationError(
                    f"cannot bound unknown signal {name!r}; use one of {BOUND_SIGNALS}"
                )
            value = number(bound, f"bound of {name!r}", "units of the signal")
            if not value > 0:
                raise SimulationError(f"bound of {name!r} must be > 0, got {bound!r}")
            limits[name] = value
        object.__setattr__(self, "limits", limits)

    @classmethod
    def of(
        cls, options: SimulationOptions | None, settings: Mapping[str, Any]
    ) -> SimulationOptions:
        """``options`` (or the defaults) with the keyword ``settings`` of ``simulate`` applied.

        Raises
        ------
        SimulationError
            ``options`` is not a SimulationOptions, or a setting's name is unknown.
        """
        if options is not None and not isinstance(options, SimulationOptions):
            raise SimulationError(f"options must be a SimulationOptions, got {options!r}")
        known = [f.name for f in fields(cls) if f.init]
        unknown = sorted(set(settings) - set(known))
        if unknown:
            raise SimulationError(f"simulate got unknown settings {unknown}; it takes {known}")
        base = {name: getattr(options, name) for name in known} if options else {}
        return cls(**{**base, **settings})

    @property
    def step(self) -> float:
        """``max_step`` [s] once :meth:`resolved` has set it."""
        if self.max_step is None:
            raise SimulationError("the integrator's step is chosen by resolved(plant, x, period)")
        return self.max_step

    def resolved(self, plant: Any, x: np.ndarray, period: float) -> SimulationOptions:
        """These options with the integrator and step fixed for ``plant`` from ``x`` at ``period``.

        ``"auto"`` becomes the choice of
        :func:`~flexjoint.plant.integrator_choice.choose_integrator` (kept in
        :attr:`choice`, and in the log's ``metadata["integrator_choice"]``), its fixed step
        capped by ``max_step`` if one was given; a ``max_step`` of None becomes 1e-4 s for
        rk4 and the period for the other methods.
        """
        method, step = self.integrator, self.max_step
        rtol, atol, choice = self.rtol, self.atol, None
        if method == "auto":
            choice = choose_integrator(plant, x, period)
            method = choice.method
            if method == "dopri5":
                rtol, atol, step = FALLBACK_RTOL, FALLBACK_ATOL, period
            else:
                step = choice.max_step if step is None else min(choice.max_step, step)
        elif step is None:
            step = 1e-4 if method == "rk4" else period
        out = replace(self, integrator=method, max_step=step, rtol=rtol, atol=atol)
        object.__setattr__(out, "choice", choice)
        return out

    def check_timing(self, period: float) -> None:
        """Refuse a ``max_step`` the integrator cannot use with a control period of ``period`` [s].

        A fixed-step method takes at most one step per period, so a ``max_step`` above the
        period asks for steps it would never take; any method refuses more steps per period
        than dopri5's step limit.
        """
        from flexjoint.plant.integrators import DOPRI5_MAX_STEPS

        if self.max_step is None:
            return
        if self.integrator in ("rk4", "rk8") and self.max_step > period * (1 + 1e-9):
            raise SimulationError(
                f"max_step {self.max_step:g} s is longer than the control period {period:g} s; "
                f"{self.integrator} steps between ticks, at most one step a period: use "
                f"max_step <= {period:g} s"
            )
        if period / self.max_step > DOPRI5_MAX_STEPS:  # a run that would never end
            raise SimulationError(
                f"max_step {self.max_step:g} s makes {period / self.max_step:.3g} steps per "
                f"control period ({period:g} s), more than {DOPRI5_MAX_STEPS}; use max_step >= "
                f"{period / DOPRI5_MAX_STEPS:g} s"
            )


def run_timing(controller: Any, duration: Any) -> tuple[float, float]:
    """The control period and the duration [s] of a run, checked.

    Raises
    ------
    SimulationError
        Either is not finite and > 0, or the run is shorter than one period.
    """
    period = number(controller.period, "controller period")
    duration = number(duration, "duration")
    if not (duration > 0 and math.isfinite(duration)):
        raise SimulationError(f"duration must be finite and > 0 [s], got {duration!r}")
    if not (period > 0 and math.isfinite(period)):
        raise SimulationError(f"controller period must be > 0 [s], got {period!r}")
    if duration < period * (1.0 - 1e-9):
        raise SimulationError(
            f"duration {duration:g} s is shorter than one control period ({period:g} s) of "
            f"{type(controller).__name__}; simulate at least {period:g} s"
        )
    return period, duration


__all__ = [
    "BOUND_SIGNALS",
    "DEFAULT_BOUNDS",
    "LOOPS",
    "SimulationOptions",
    "TickCallback",
    "run_timing",
]
