"""Rows of ``flexjoint bench`` for the whole-run native loop (:mod:`flexjoint.loop.native_loop`).

:func:`bench_native_loop` times whole runs of the IRIS scenarios with ``loop="native"``
(every tick in compiled code), next to the Python-loop rows of
:func:`~flexjoint.benchmarking.timing.bench_simulation` (which time each tick through
``on_tick`` and so run the Python loop).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence

import numpy as np

from flexjoint.loop.native_loop import loop_reason
from flexjoint.scenarios import IRIS_SCENARIOS, build

#: The scenarios timed by default: the adaptive + robust one is the issue's target.
LOOP_SCENARIOS: tuple[str, ...] = ("iris-known", "iris-adaptive-robust")


def bench_native_loop(
    sim_s: float,
    names: Sequence[str] | None = None,
    integrators: Sequence[str] = ("rk4", "dopri5"),
    repeats: int = 3,
) -> list[dict]:
    """Rows ``sim:loop`` (``sim:loop:dopri5``): wall time of whole native-loop runs.

    Each row is the median over ``repeats`` runs of ``sim_s`` [s] simulated (fresh
    objects each; building them is not timed); ``median_us`` is that wall time per
    control tick (``p90_us`` the slowest run's, ``iqr_us`` the runs' interquartile
    range). Scenarios the native loop does not cover are left out.
    """
    rows = []
    for name, integrator in itertools.product(names or LOOP_SCENARIOS, integrators):
        if name not in IRIS_SCENARIOS:
            continue
        walls, status = [], "?"
        for _ in range(max(1, repeats)):
            built = build(name, sim_s)
            if loop_reason(built.plant, built.controller) is not None:
                break
            start = time.perf_counter()
            log = built.simulate(
                integrator=integrator, progress=False, raise_on_divergence=False, loop="native"
            )
            walls.append(time.perf_counter() - start)
            status = log.status
        if not walls:
            continue
        wall = sorted(walls)[len(walls) // 2]
        ticks = len(log)
        rows.append(
            {
                "robot": "iris",
                "controller": name,
                "metric": "sim:loop" if integrator == "rk4" else f"sim:loop:{integrator}",
                "n_joints": 2,
                "median_us": wall / max(ticks, 1) * 1e6,  # per tick, of the median run
                "p90_us": max(walls) / max(ticks, 1) * 1e6,  # per tick, of the slowest run
                "iqr_us": float(np.subtract(*np.percentile(walls, [75, 25])))
                / max(ticks, 1)
                * 1e6,  # per tick, between the runs
                "n": len(walls),
                "sim_s": (ticks - 1) * built.controller.period,
                "wall_s": wall,
                "ratio": (ticks - 1) * built.controller.period / wall,
                "status": status,
                "integrator": integrator,
                "backend": "native-loop",
            }
        )
    return rows


__all__ = ["LOOP_SCENARIOS", "bench_native_loop"]
