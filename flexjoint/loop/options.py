"""The settings of one :func:`~flexjoint.loop.simulation.simulate` run: one validated value."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from flexjoint.controllers.base import ControlOutput
from flexjoint.exceptions import FlexJointError, SimulationError
from flexjoint.loop.checks import START_TOLERANCE, check_settings, number
from flexjoint.native.schema import ROW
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
        ``"rk4"`` or ``"rk8"`` with steps of at most ``max_step`` [s], ``"adaptive"``
        or ``"dopri5"``, between ticks (the torque held).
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

    integrator: str = "rk4"
    max_step: float = 1e-4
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

    def __post_init__(self) -> None:
        step, tol = check_settings(self.integrator, self.max_step, self.start_tolerance)
        object.__setattr__(self, "max_step", step)
        object.__setattr__(self, "start_tolerance", tol)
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

    def check_timing(self, period: float) -> None:
        """Refuse a ``max_step`` that makes more dopri5-limit steps than a period can take."""
        from flexjoint.plant.integrators import DOPRI5_MAX_STEPS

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
