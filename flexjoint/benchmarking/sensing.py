"""What the sensors cost: the same scenario run clean and with its realistic sensors.

Rows ``sensors`` (one per scenario): the median wall time of ``repeats``
noisy runs over the median of ``repeats`` clean runs, interleaved (clean, noisy,
clean, ...) so that both see the same load. RK4 at its fixed 1e-4 s step, so the
plant does the same work whatever the controller does with the noise; the target
of issue 13 is a ratio <= 1.2.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from flexjoint.scenarios import build
from flexjoint.scenarios.sensing import iris_sensors

#: The scenarios timed: the two IRIS controllers of the ``*-sensors`` scenarios.
SENSOR_CASES: tuple[str, ...] = ("iris-known", "iris-adaptive-robust")


def bench_sensors(
    sim_s: float, repeats: int = 5, names: Sequence[str] = SENSOR_CASES, backend: str = "auto"
) -> list[dict]:
    """Rows ``sensors``: ``median_us`` per tick with sensors, ``ratio`` noisy / clean."""
    rows = []
    for name in names:
        walls: dict[str, list[float]] = {"clean": [], "sensors": []}
        ticks, status, plant_backend = 0, "?", "?"
        for _ in range(repeats):
            for kind in ("clean", "sensors"):
                built = build(name, sim_s, backend=backend)
                sensors = iris_sensors() if kind == "sensors" else None
                start = time.perf_counter()
                log = built.simulate(progress=False, raise_on_divergence=False, sensors=sensors)
                walls[kind].append(time.perf_counter() - start)
                ticks, status = len(log), log.status if kind == "sensors" else status
                plant_backend = built.plant.backend
        clean, noisy = float(np.median(walls["clean"])), float(np.median(walls["sensors"]))
        rows.append(
            {
                "robot": "iris",
                "controller": name,
                "metric": "sensors",
                "n_joints": 2,
                "median_us": 1e6 * noisy / max(ticks, 1),
                "clean_us": 1e6 * clean / max(ticks, 1),
                "iqr_us": float(1e6 * np.subtract(*np.percentile(walls["sensors"], [75, 25])))
                / max(ticks, 1),
                "p90_us": 1e6 * float(np.percentile(walls["sensors"], 90)) / max(ticks, 1),
                "n": repeats,
                "ratio": noisy / clean,
                "sim_s": sim_s,
                "status": status,
                "backend": plant_backend,
            }
        )
    return rows


__all__ = ["SENSOR_CASES", "bench_sensors"]
