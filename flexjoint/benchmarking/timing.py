"""Timing for ``flexjoint bench``: statistics, timed loops, recorded measurements, the floor.

**step**: ``controller.step`` replayed (after ``reset()``) on measurements
recorded from a short closed loop (:func:`record`); **floor**, interleaved on the
same measurements, the Pinocchio calls a step cannot avoid (:func:`floor_calls`);
**sim**: wall time of the IRIS scenarios. Medians, IQRs and 90th percentiles [us].
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.benchmarking.cases import CONTROLLERS, Case
from flexjoint.controllers.base import ControlOutput
from flexjoint.loop.simulation import simulate
from flexjoint.plant.measurement import Measurement
from flexjoint.scenarios import IRIS_SCENARIOS, build
from flexjoint.system.constrained_robot import ConstrainedRobot

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def summary(samples_ns: Sequence[float] | np.ndarray) -> dict[str, float]:
    """Median, interquartile range and 90th percentile [us] of timings given in [ns]."""
    a = np.asarray(samples_ns, dtype=float) * 1e-3
    p25, p50, p75, p90 = np.percentile(a, [25, 50, 75, 90])
    return {
        "median_us": float(p50),
        "iqr_us": float(p75 - p25),
        "p90_us": float(p90),
        "n": int(a.size),
    }


def timed(fns: Sequence[Callable], items: Sequence[Any], out: list[int]) -> None:
    """Append to ``out`` the time [ns] of calling every one of ``fns`` on each of ``items``."""
    clock = time.perf_counter_ns
    for m in items:
        t0 = clock()
        for f in fns:
            f(m)
        out.append(clock() - t0)


def record(case: Case, ticks: int) -> list[Measurement]:
    """Measurements (with rotor angles) of ``ticks`` ticks of a two-stage known closed loop."""
    ctrl, kept = case.controller("two-stage")[0], []
    inner = ctrl.step

    def step(m: Measurement) -> ControlOutput:
        kept.append(m)
        return inner(m)

    ctrl.step = step  # type: ignore[method-assign,assignment]
    ctrl.uses_rotor_angles = True  # RotorMeasurement is a Measurement: it feeds every controller
    simulate(
        case.plant,
        ctrl,
        case.x0,
        (ticks - 0.5) * ctrl.period,
        progress=False,
        raise_on_divergence=False,
    )
    return kept


def floor_calls(system: ConstrainedRobot, regressor: bool) -> dict[str, Callable]:
    """The Pinocchio calls a step cannot avoid, by name, on a private ``pin.Data``.

    Kinematics (joint Jacobians and their rate, the constraint frames' placement,
    Jacobian and Jacobian rate), ``crba``, Coriolis matrix, gravity; with
    ``regressor`` also the three joint-torque regressors of the polarized
    Slotine-Li regressor ``Y = [R(q'+w, 2w') - R(q'-w, -2w')] / 4 + R(0, 0)``.
    """
    model = system.robot.model
    data = model.createData()
    zero = np.zeros(system.n)

    def kinematics(m: Measurement) -> None:
        pin.computeJointJacobiansTimeVariation(model, data, m.q, m.dq)
        for fid in system.frame_ids:
            pin.updateFramePlacement(model, data, fid)
            pin.getFrameJacobian(model, data, fid, LWA)
            pin.getFrameJacobianTimeVariation(model, data, fid, LWA)

    calls: dict[str, Callable] = {
        "kinematics": kinematics,
        "crba": lambda m: pin.crba(model, data, m.q),
        "coriolis": lambda m: pin.computeCoriolisMatrix(model, data, m.q, m.dq),
        "gravity": lambda m: pin.computeGeneralizedGravity(model, data, m.q),
    }
    if regressor:

        def regressors(m: Measurement) -> None:
            q, v = m.q, m.dq  # stand-ins for (q' + w, 2 w'), (q' - w, -2 w'): same cost
            pin.computeJointTorqueRegressor(model, data, q, v, v)
            pin.computeJointTorqueRegressor(model, data, q, -v, v)
            pin.computeJointTorqueRegressor(model, data, q, zero, zero)

        calls["regressor x3"] = regressors
    return calls


def bench_case(
    case: Case, ticks: int, passes: int, breakdown: bool = True, python: bool = True
) -> list[dict]:
    """Rows ``step``, ``floor`` (and ``call:*``, ``step:python``) for every controller on one case.

    ``step`` is the controller as built by default (``backend="auto"``: the compiled
    step where available); with ``python``, ``step:python`` times the Python reference
    step in the same passes (its ``ratio``: python median / step median).
    """
    meas = record(case, ticks)
    ctrls, slow, calls = {}, {}, {}
    steps: dict[str, list[int]] = {k: [] for k in CONTROLLERS}
    slow_t: dict[str, list[int]] = {k: [] for k in CONTROLLERS}
    floor_t: dict[str, list[int]] = {k: [] for k in CONTROLLERS}  # interleaved with the steps
    for kind in CONTROLLERS:
        ctrls[kind], system = case.controller(kind)
        if python:
            slow[kind] = case.controller(kind, backend="python")[0]
        calls[kind] = floor_calls(system, regressor=kind == "adaptive-robust")
    for p in range(passes + 1):  # pass 0 warms up and is dropped
        for kind in CONTROLLERS:
            ctrls[kind].reset()
            timed((ctrls[kind].step,), meas, steps[kind])
            timed(tuple(calls[kind].values()), meas, floor_t[kind])
            if python:
                slow[kind].reset()
                timed((slow[kind].step,), meas, slow_t[kind])
            if p == 0:
                steps[kind], floor_t[kind], slow_t[kind] = [], [], []
    rows = []
    base = {"robot": case.name, "n_joints": case.n}
    for kind in CONTROLLERS:
        s, f = summary(steps[kind]), summary(floor_t[kind])
        rows.append(
            {
                **base,
                "controller": kind,
                "metric": "step",
                **s,
                "ratio": s["median_us"] / f["median_us"],
            }
        )
        rows.append({**base, "controller": kind, "metric": "floor", **f, "ratio": 1.0})
        if python:
            ps = summary(slow_t[kind])
            rows.append(
                {
                    **base,
                    "controller": kind,
                    "metric": "step:python",
                    **ps,
                    "ratio": ps["median_us"] / s["median_us"],
                }
            )
    if breakdown:
        for name, fn in calls["adaptive-robust"].items():
            out: list[int] = []
            timed((fn,), meas * passes, out)
            rows.append(
                {
                    **base,
                    "controller": "pinocchio",
                    "metric": f"call:{name}",
                    **summary(out),
                    "ratio": 1.0,
                }
            )
    return rows


def bench_simulation(
    sim_s: float,
    names: Sequence[str] | None = None,
    integrators: Sequence[str] = ("rk4", "dopri5"),
) -> list[dict]:
    """Rows ``sim`` (per-tick wall time, real-time factor) for each IRIS scenario.

    One row per scenario and integrator: metric ``sim`` for ``"rk4"`` at 1e-4 s (the
    default), ``sim:dopri5`` for ``"dopri5"``; ``backend`` says whether the plant ran
    natively.
    """
    rows, stamps = [], []  # stamps: the start, then one per control tick

    def on_tick(t: float, x: np.ndarray, out: ControlOutput) -> None:
        stamps.append(time.perf_counter_ns())

    for name, integrator in itertools.product(names or IRIS_SCENARIOS, integrators):
        built = build(name, sim_s)
        stamps[:] = [time.perf_counter_ns()]
        log = built.simulate(
            integrator=integrator, progress=False, on_tick=on_tick, raise_on_divergence=False
        )
        wall = (time.perf_counter_ns() - stamps[0]) * 1e-9
        simulated = max(len(stamps) - 2, 1) * built.controller.period  # ticks at 0, T, ..., t_end
        stamps += [] if len(stamps) > 1 else [time.perf_counter_ns()]
        rows.append(
            {
                "robot": "iris",
                "controller": name,
                "metric": "sim" if integrator == "rk4" else f"sim:{integrator}",
                "n_joints": 2,
                **summary(np.diff(stamps)),
                "sim_s": simulated,
                "wall_s": wall,
                "ratio": simulated / wall,
                "status": log.metadata.get("status", "?"),
                "integrator": integrator,
                "backend": built.plant.backend,
            }
        )
    return rows


__all__ = ["bench_case", "bench_simulation", "floor_calls", "record", "summary", "timed"]
