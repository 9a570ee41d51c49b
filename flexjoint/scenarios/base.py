"""What a scenario is: :class:`Scenario` (a named builder) and :class:`Built` (its objects)."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexjoint.controllers.base import Controller
from flexjoint.estimation.settings import settings_for
from flexjoint.loop.runlog import RunLog
from flexjoint.loop.simulation import simulate
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.sensors import Sensors

#: ``builder(**options) -> (plant, controller, x0, metadata)``.
Builder = Callable[..., tuple[Plant, Controller, np.ndarray, dict[str, Any]]]


@dataclass(frozen=True)
class Built:
    """A ready-to-run scenario: plant, controller, initial state, duration, metadata.

    Attributes
    ----------
    plant
        The truth (its own robot object).
    controller
        The controller, built on its own model (a separate robot object).
    x0
        Initial state (4 n,) of the plant.
    duration
        Simulated time [s].
    metadata
        What the run log records about the scenario (name, gains, models, ...).
    sensors
        The controller's sensors (docs/sensors.md), or None: the exact A1 signals.
    """

    plant: Plant
    controller: Controller
    x0: np.ndarray
    duration: float
    metadata: dict[str, Any] = field(default_factory=dict)
    sensors: Sensors | None = None

    def simulate(self, **options: Any) -> RunLog:
        """Run it: :func:`~flexjoint.loop.simulation.simulate` of plant, controller, x0, duration.

        The log records :attr:`metadata`; ``options`` go to ``simulate``
        (``integrator``, ``max_step``, ``progress``, ``on_tick``, ...; ``sensors``
        defaults to :attr:`sensors`).
        """
        options.setdefault("sensors", self.sensors)
        return simulate(
            self.plant,
            self.controller,
            self.x0,
            self.duration,
            metadata=self.metadata,
            **options,
        )


def _parts(name: str, result: Any) -> tuple[Plant, Controller, np.ndarray, dict[str, Any]]:
    """A builder's ``(plant, controller, x0, metadata)``, or a :class:`ScenarioError`."""
    if not isinstance(result, (tuple, list)) or len(result) != 4:
        got = f"{len(result)} values" if isinstance(result, (tuple, list)) else repr(result)[:80]
        raise ScenarioError(
            f"the builder of scenario {name!r} returned {got}; a builder returns (plant, "
            "controller, x0, metadata) (flexjoint.scenarios.base.Builder)"
        )
    plant, controller, x0, meta = result
    if not isinstance(plant, Plant):
        raise ScenarioError(
            f"the builder of scenario {name!r} returned {type(plant).__name__} as its plant; "
            "the first value must be a flexjoint Plant"
        )
    if not isinstance(meta, Mapping):
        raise ScenarioError(
            f"the builder of scenario {name!r} returned {type(meta).__name__} as its metadata; "
            "the fourth value must be a dict"
        )
    return plant, controller, x0, dict(meta)


#: ``derivatives`` of a scenario's controller with an estimator (docs/estimation.md).
ESTIMATED_DERIVATIVES = "model-backward"
#: The options of :meth:`Scenario.build` that a scenario with sensors takes besides its
#: builder's (they set its sensors and the estimator between them and the controller).
SENSOR_OPTIONS: tuple[str, ...] = ("seed", "noise", "delay", "estimator")


def _sensors(preset: Sensors, noise: Any, delay: Any) -> Sensors:
    """``preset`` with its noise times ``noise`` and every measured signal ``delay`` ticks late."""
    if noise is not None:
        if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not 0 <= noise < 1e6:
            raise ScenarioError(
                f"noise must be a factor in [0, 1e6) on the preset's noise levels, got {noise!r}"
            )
        preset = preset.scaled(float(noise))
    if delay is not None:
        if isinstance(delay, bool) or not isinstance(delay, int) or not 0 <= delay <= 10_000:
            raise ScenarioError(
                f"delay must be a whole number of control ticks in [0, 10000], got {delay!r}"
            )
        preset = preset.with_delay(delay)
    return preset


@dataclass(frozen=True)
class Scenario:
    """A named scenario.

    Attributes
    ----------
    name
        CLI name.
    description
        One line.
    duration
        Default simulated time [s].
    figure
        The paper figure it corresponds to ("" if none).
    builder
        ``builder(**options) -> (plant, controller, x0, metadata)``.
    sensors
        ``sensors(seed)`` gives the controller's sensors (docs/sensors.md), or None
        (the exact A1 signals of the paper).
    estimator
        The estimation stage between them and the controller (a name of
        :data:`~flexjoint.estimation.ESTIMATORS`, docs/estimation.md).
    estimator_options
        ``(field, value)`` pairs of that estimator's settings (e.g. the process
        noise of a filter whose model is wrong on purpose).
    options
        The builder keywords this scenario uses (an option it would ignore is
        refused); None: those of the builder's signature (any, if it takes ``**``).
    gain_names
        The gains its controller uses (``gains`` entries); None: all five.
    """

    name: str
    description: str
    duration: float
    figure: str
    builder: Builder
    sensors: Callable[[int], Sensors] | None = None
    estimator: str = "none"
    estimator_options: tuple[tuple[str, Any], ...] = ()
    options: tuple[str, ...] | None = None
    gain_names: tuple[str, ...] | None = None

    def accepted_options(self) -> tuple[str, ...] | None:
        """The options :meth:`build` takes (:data:`SENSOR_OPTIONS` with sensors); None: any."""
        seed = SENSOR_OPTIONS if self.sensors is not None else ()
        if self.options is not None:
            return (*self.options, *seed)
        try:
            params = list(inspect.signature(self.builder).parameters.values())
        except (TypeError, ValueError):  # no signature to read: anything goes to the builder
            return None
        if any(p.kind is p.VAR_KEYWORD for p in params):
            return None
        kinds = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
        return (*(p.name for p in params if p.kind in kinds), *seed)

    def check_options(self, options: Any) -> None:
        """Refuse options this scenario does not take or would ignore, listing those it takes."""
        accepted = self.accepted_options()
        unknown = sorted(set(options) - set(accepted)) if accepted is not None else []
        if unknown:
            raise ScenarioError(
                f"scenario {self.name!r} does not take option(s) {unknown} (it would ignore "
                f"them); it takes {list(accepted or ())}"
            )

    def build(self, duration: float | None = None, /, **options: Any) -> Built:
        """Build fresh objects (``duration`` overrides the default).

        ``duration`` is positional, so a builder may take an option of that name too (a
        user builder whose motion depends on it, as ``arm_scenario``'s does).

        ``options`` go to the builder: IRIS scenarios take ``derivatives``
        (``"difference"`` or ``"model"``), ``order`` (5 or 9, the reference) and,
        for the adaptive ones, ``adaptation_gain`` and ``base`` (base parameters);
        Panda scenarios take ``derivatives``. Every scenario takes ``backend``
        (``"auto"``, ``"native"`` or ``"python"``) for its plant and controller;
        a scenario with sensors takes ``seed`` (of the sensor noise, default 0),
        ``noise`` (a factor >= 0 on every noise level and bias of its preset, default 1),
        ``delay`` (the delay of every measured signal [ticks], default the preset's) and
        ``estimator`` (a name of :data:`~flexjoint.estimation.ESTIMATORS`, default
        :attr:`estimator`), built with default settings for those sensors (so told
        the delay); with one, ``derivatives`` defaults to :data:`ESTIMATED_DERIVATIVES`.
        """
        seed = options.pop("seed", 0)
        noise, delay = options.pop("noise", None), options.pop("delay", None)
        if self.sensors is None and (seed != 0 or noise is not None or delay is not None):
            given = [k for k, v in (("seed", seed != 0), ("noise", noise), ("delay", delay)) if v]
            raise ScenarioError(
                f"scenario {self.name!r} has no sensors: it takes no {', '.join(given)} "
                "(the *-sensors scenarios do)"
            )
        sensors = None if self.sensors is None else _sensors(self.sensors(seed), noise, delay)
        name = options.pop("estimator", self.estimator)
        self.check_options(options)
        own = dict(self.estimator_options) if name == self.estimator else {}
        chosen = settings_for(name, sensors, **own)
        if chosen is not None:  # tau_sd', tau_sd'' by the chain rule along the estimates
            options["estimator"] = chosen
            options.setdefault("derivatives", ESTIMATED_DERIVATIVES)
        try:
            result = self.builder(**options)
        except TypeError as exc:
            if "unexpected keyword argument" not in str(exc):
                raise
            raise ScenarioError(
                f"scenario {self.name!r} does not take option(s) {sorted(options)}: {exc}"
            ) from None
        plant, controller, x0, meta = _parts(self.name, result)
        T = self.duration if duration is None else float(duration)
        if not T > 0:
            raise ScenarioError(f"duration must be > 0 [s], got {duration!r}")
        meta = {
            "scenario": self.name,
            "description": self.description,
            "figure": self.figure,
            **meta,
        }
        return Built(plant, controller, x0, T, meta, sensors)


__all__ = ["ESTIMATED_DERIVATIVES", "SENSOR_OPTIONS", "Builder", "Built", "Scenario"]
