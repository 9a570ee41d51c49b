"""One run of a sweep, as a worker process executes it: build, simulate, measure.

:func:`execute` is what the Dask workers call; it returns plain data (the
metrics, the wall time, the error of a run that raised) and never raises for a
run that fails: that run's row then says why.
"""

from __future__ import annotations

import importlib
import os
import socket
import time
from collections.abc import Mapping
from typing import Any

from flexjoint.analysis.metrics import run_metrics
from flexjoint.loop.runlog import RunLog
from flexjoint.scenarios import Built, Scenario, get_scenario
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.sweeps.params import run_keywords


def scenario_of(name: str, duration: float) -> Scenario:
    """A built-in scenario, or a user builder ``"module:function"`` as a :class:`Scenario`.

    The user builder takes the builder keywords (``model_error``, ``gains`` and
    the ``option.*`` ones it accepts) and returns ``(plant, controller, x0,
    metadata)`` like the built-in builders.
    """
    if ":" not in name:
        return get_scenario(name)
    module_name, _, attr = name.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ScenarioError(
            f"scenario {name!r}: cannot import module {module_name!r} ({exc}); the module must "
            "be importable on every worker (PYTHONPATH)"
        ) from None
    builder = getattr(module, attr, None)
    if not callable(builder):
        raise ScenarioError(f"scenario {name!r}: {module_name} has no function {attr!r}")
    return Scenario(name, f"user builder {name}", duration, "", builder)


def build_run(scenario: str, duration: float, params: Mapping[str, Any]) -> tuple[Built, dict]:
    """The built scenario of one run and its ``simulate`` keywords."""
    builder_kw, sim_kw = run_keywords(params)
    built = scenario_of(scenario, duration).build(duration, **builder_kw)
    return built, sim_kw


def simulate_run(scenario: str, duration: float, params: Mapping[str, Any]) -> RunLog:
    """Build and simulate one run (diverged runs keep their log), metadata included."""
    built, sim_kw = build_run(scenario, duration, params)
    log = built.simulate(raise_on_divergence=False, progress=False, **sim_kw)
    log.metadata["sweep_parameters"] = dict(params)
    return log


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def execute(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one task ``{"scenario", "duration", "settle", "params"}``; its result row.

    Returns the metrics (:data:`~flexjoint.sweeps.store.METRIC_COLUMNS`); a run
    that raised has status ``"failed"`` and its message in ``error``.
    """
    start = time.perf_counter()
    out: dict[str, Any] = {"worker": _worker_name()}
    try:
        log = simulate_run(task["scenario"], task["duration"], task["params"])
        m = run_metrics(log, task["settle"])
    except Exception as exc:  # a failed run is a result: its row says why
        out.update(status="failed", reason=str(exc), error=f"{type(exc).__name__}: {exc}")
    else:
        out.update(
            status=m.status,
            reason=m.reason,
            max_tracking_error=m.max_tracking_error,
            max_force_error=m.max_force_error,
            max_input=m.max_input,
            max_drift=m.max_drift,
            max_input_step=m.max_input_step,
            t_end=m.duration,
            error=None,
        )
    out["wall_s"] = time.perf_counter() - start
    return out


__all__ = ["build_run", "execute", "scenario_of", "simulate_run"]
