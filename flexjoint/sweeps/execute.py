"""One run of a sweep, as a worker process executes it: build, simulate, measure.

:func:`execute` runs one task and :func:`execute_batch` several (what the Dask workers
call: one task per batch of runs, :mod:`~flexjoint.sweeps.runner`); each returns plain
data (the metrics, the wall and simulation times, the error of a run that raised) and
never raises for a run that fails: that run's row then says why.

A worker keeps the scenarios it built (:data:`BUILT_ENTRIES`, least recently used out)
for the runs that share one: the same scenario, duration and builder keywords, which
differ only in ``sim.*`` parameters. ``simulate`` resets the controller and builds the
sensor stage afresh at every run, so a reused build runs as a fresh one does
(``tests/test_sweeps_execute.py``).
"""

from __future__ import annotations

import importlib
import json
import os
import socket
import time
from collections import OrderedDict
from collections.abc import Mapping, Sequence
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


#: Built scenarios a worker process keeps for the runs that share them.
BUILT_ENTRIES = 8
_BUILT: OrderedDict[str, Built] = OrderedDict()


def build_run(
    scenario: str, duration: float, params: Mapping[str, Any], *, reuse: bool = False
) -> tuple[Built, dict]:
    """The built scenario of one run and its ``simulate`` keywords.

    ``reuse``: take the build from this process's last :data:`BUILT_ENTRIES` builds when
    one has the same scenario, duration and builder keywords, and keep this one.
    """
    builder_kw, sim_kw = run_keywords(params)
    if not reuse:
        return scenario_of(scenario, duration).build(duration, **builder_kw), sim_kw
    key = json.dumps([scenario, duration, builder_kw], sort_keys=True, default=repr)
    if key in _BUILT:
        _BUILT.move_to_end(key)
        return _BUILT[key], sim_kw
    built = scenario_of(scenario, duration).build(duration, **builder_kw)
    _BUILT[key] = built
    while len(_BUILT) > BUILT_ENTRIES:
        _BUILT.popitem(last=False)
    return built, sim_kw


def simulate_run(
    scenario: str, duration: float, params: Mapping[str, Any], *, reuse: bool = False
) -> RunLog:
    """Build (or reuse, see :func:`build_run`) and simulate one run; diverged runs keep their log.

    The log's ``metadata["sim_s"]`` is the wall time [s] of ``simulate`` alone.
    """
    built, sim_kw = build_run(scenario, duration, params, reuse=reuse)
    start = time.perf_counter()
    log = built.simulate(raise_on_divergence=False, progress=False, **sim_kw)
    log.metadata["sim_s"] = time.perf_counter() - start
    log.metadata["sweep_parameters"] = dict(params)
    return log


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def execute(task: Mapping[str, Any], *, reuse: bool = False) -> dict[str, Any]:
    """Run one task ``{"scenario", "duration", "settle", "params"}``; its result row.

    Returns the metrics (:data:`~flexjoint.sweeps.store.METRIC_COLUMNS`), ``wall_s`` (the
    whole task) and ``sim_s`` (``simulate`` alone) [s]; a run that raised has status
    ``"failed"`` and its message in ``error``. ``reuse`` as :func:`build_run`.
    """
    start = time.perf_counter()
    out: dict[str, Any] = {"worker": _worker_name()}
    try:
        log = simulate_run(task["scenario"], task["duration"], task["params"], reuse=reuse)
        out["sim_s"] = log.metadata["sim_s"]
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


def execute_batch(tasks: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """:func:`execute` each task in turn, reusing builds between them; their result rows."""
    return [execute(task, reuse=True) for task in tasks]


__all__ = ["BUILT_ENTRIES", "build_run", "execute", "execute_batch", "scenario_of", "simulate_run"]
