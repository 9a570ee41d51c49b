"""What a sweep parameter names, and how one run's parameters reach the scenario.

A parameter is ``NAMESPACE.NAME``:

``option.NAME``
    a keyword of the scenario's builder (``adaptation_gain``, ``order``,
    ``derivatives``, ``backend``, ...; whatever the builder takes, options added
    later included). Checked by building the first run before the sweep starts.
``model.NAME``
    the controller's model error, a :class:`~flexjoint.scenarios.model_error.ModelError`
    field: ``size``, ``pattern``, ``links``, ``inertia``, ``damping``, ``stiffness``
    (passed as the builder keyword ``model_error``; groups not named are right).
``gains.NAME``
    a gain overriding the scenario's: ``K_lD``, ``Lambda_l``, ``k_I``, ``K_tD``,
    ``Lambda_t`` (the builder keyword ``gains``; scalars broadcast over joints).
``sim.NAME``
    a keyword of :func:`~flexjoint.loop.simulation.simulate` (``integrator``,
    ``max_step``, ...).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from flexjoint.loop.options import SimulationOptions
from flexjoint.scenarios.model_error import ModelError
from flexjoint.sweeps.errors import SweepSpecError

MODEL_FIELDS: tuple[str, ...] = ("size", "pattern", "links", "inertia", "damping", "stiffness")
GAIN_NAMES: tuple[str, ...] = ("K_lD", "Lambda_l", "k_I", "K_tD", "Lambda_t")
#: ``simulate`` keywords a sweep sets itself (not parameters).
SIM_RESERVED: tuple[str, ...] = (
    "plant",
    "controller",
    "x0",
    "duration",
    "progress",
    "metadata",
    "on_tick",
    "raise_on_divergence",
)
#: Builder keywords a sweep fills from ``model.*`` and ``gains.*``.
OPTION_RESERVED: dict[str, str] = {"model_error": "model.*", "gains": "gains.*"}
NAMESPACES: tuple[str, ...] = ("option", "model", "gains", "sim")


def sim_keywords() -> tuple[str, ...]:
    """The ``simulate`` keywords a ``sim.*`` parameter may set (``SimulationOptions`` fields)."""
    names = [f.name for f in dataclasses.fields(SimulationOptions)]
    return tuple(n for n in names if n not in SIM_RESERVED)


def check_name(name: str) -> str:
    """``name`` if it is a valid parameter name, else a :class:`SweepSpecError` naming it."""
    space, dot, key = name.partition(".")
    if not dot or not key or space not in NAMESPACES:
        raise SweepSpecError(
            f"unknown parameter {name!r}: a parameter is NAMESPACE.NAME with NAMESPACE one of "
            f"{list(NAMESPACES)} (e.g. 'model.size', 'option.adaptation_gain', 'gains.K_lD')"
        )
    known: tuple[str, ...] | None = None
    if space == "model":
        known = MODEL_FIELDS
    elif space == "gains":
        known = GAIN_NAMES
    elif space == "sim":
        known = sim_keywords()
    elif key in OPTION_RESERVED:
        raise SweepSpecError(
            f"parameter {name!r}: the builder keyword {key!r} is set from the "
            f"{OPTION_RESERVED[key]} parameters; use those"
        )
    elif not key.isidentifier():
        raise SweepSpecError(f"parameter {name!r}: {key!r} is not a keyword name")
    if known is not None and key not in known:
        raise SweepSpecError(f"unknown parameter {name!r}: {space}.* takes {list(known)}")
    return name


def run_keywords(params: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """One run's parameters as (builder keywords, ``simulate`` keywords)."""
    builder: dict[str, Any] = {}
    sim: dict[str, Any] = {}
    model: dict[str, Any] = {}
    gains: dict[str, Any] = {}
    for name, value in params.items():
        space, _, key = check_name(name).partition(".")
        {"option": builder, "sim": sim, "model": model, "gains": gains}[space][key] = value
    if model:
        builder["model_error"] = ModelError(**model)
    if gains:
        builder["gains"] = gains
    return builder, sim


__all__ = [
    "GAIN_NAMES",
    "MODEL_FIELDS",
    "NAMESPACES",
    "OPTION_RESERVED",
    "SIM_RESERVED",
    "check_name",
    "run_keywords",
    "sim_keywords",
]
