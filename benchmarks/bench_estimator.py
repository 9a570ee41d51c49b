"""What the estimation stage costs per tick, against the two-stage step without it.

    python benchmarks/bench_estimator.py [--scenario panda-table-sensors] [--ticks 300]

Records the readings of a short run of the scenario (its sensors, no estimator),
then replays them through the controller's step (``controller.tick`` from its
state, so every call does the same work as in a run): the two-stage step in
Python and compiled, with differences and with ``model-backward`` derivatives, and
with each estimator (``kalman`` with the scenario's options, compiled and in Python;
``savgol`` before the compiled step). Prints the median time per tick [us] of each
and the estimator's share (the step with it less the same step without it, over
the compiled step with differences), then the filter alone (``estimate`` and
``sent`` a tick, compiled and Python). Medians of repeats; the machine is shared.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from flexjoint.plant.measurement import Measurement
from flexjoint.scenarios import build, get_scenario


def readings(name: str, ticks: int) -> tuple[list[Measurement], np.ndarray]:
    """The measurements a controller receives over ``ticks`` ticks of scenario ``name``.

    And the torques (ticks, n) [N m] it sent.
    """
    b = build(name, ticks * 1e-3, estimator="none")
    log = b.simulate(progress=False)
    s = log.signals
    return [
        Measurement(
            float(log.t[i]),
            s["meas_q"][i],
            s["meas_dq"][i],
            s["meas_tau_s"][i],
            s["meas_dtau_s"][i],
            s["meas_lam"][i],
            s["meas_dlam"][i],
        )
        for i in range(len(log))
    ], s["u"]


def per_tick(name: str, ms: list[Measurement], repeats: int, **options: object) -> float:
    """Median over ``repeats`` of the mean time per tick [s] of replaying ``ms``."""
    times = []
    for _ in range(repeats):
        c = build(name, 0.01, **options).controller
        state = c.state
        start = time.perf_counter()
        for m in ms:
            _, state = c.tick(m, state)
        times.append((time.perf_counter() - start) / len(ms))
    return float(np.median(times))


def filter_alone(
    name: str, ms: list[Measurement], u: np.ndarray, repeats: int, **options: object
) -> float:
    """Median over ``repeats`` of the mean time per tick [s] of the filter's estimate and sent."""
    est = build(name, 0.01, estimator="kalman", **options).controller.estimator
    times = []
    for _ in range(repeats):
        state = est.initial()
        start = time.perf_counter()
        for m, sent in zip(ms, u, strict=True):
            _, state = est.estimate(m, state)
            state = est.sent(state, sent)
        times.append((time.perf_counter() - start) / len(ms))
    return float(np.median(times))


def main(argv: list[str] | None = None) -> int:
    """Print the table (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="panda-table-sensors")
    parser.add_argument("--ticks", type=int, default=200)  # Panda raw diverges at 0.215 s
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    name = args.scenario
    get_scenario(name)
    ms, u = readings(name, args.ticks)
    d = "model-backward"
    cases = {
        "two-stage, compiled (difference)": {"estimator": "none", "backend": "auto"},
        "two-stage, compiled (model-backward)": {
            "estimator": "none",
            "backend": "auto",
            "derivatives": d,
        },
        "two-stage, Python (difference)": {"estimator": "none", "backend": "python"},
        "two-stage, Python (model-backward)": {
            "estimator": "none",
            "backend": "python",
            "derivatives": d,
        },
        "kalman + model-backward, compiled": {"estimator": "kalman"},
        "kalman + model-backward, Python": {"estimator": "kalman", "backend": "python"},
        "savgol + model-backward, compiled step": {"estimator": "savgol"},
    }
    us = {k: 1e6 * per_tick(name, ms, args.repeats, **o) for k, o in cases.items()}
    print(f"{name}, {len(ms)} ticks, medians of {args.repeats}:")
    for k, v in us.items():
        print(f"  {k}: {v:.1f} us/tick")
    step = us["two-stage, compiled (difference)"]
    for k, base in (
        ("kalman + model-backward, compiled", "two-stage, compiled (model-backward)"),
        ("kalman + model-backward, Python", "two-stage, Python (model-backward)"),
        ("savgol + model-backward, compiled step", "two-stage, compiled (model-backward)"),
    ):
        extra = us[k] - us[base]
        print(
            f"  {k}, less the step without it: {extra:.1f} us/tick = {extra / step:.2f} x "
            "the compiled step (difference)"
        )
    compiled = 1e6 * filter_alone(name, ms, u, args.repeats)
    python = 1e6 * filter_alone(name, ms, u, args.repeats, backend="python")
    print(
        f"  the Kalman filter alone: compiled {compiled:.1f} us/tick ({compiled / step:.2f} x the "
        f"compiled step), Python {python:.1f} us/tick; Python / compiled {python / compiled:.1f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
