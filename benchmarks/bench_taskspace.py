"""Benchmark the compiled step with a task-space reference against a polynomial one.

Run ``python benchmarks/bench_taskspace.py`` (``--quick`` for a short run). For
Panda and UR5 on a table (``flexjoint.benchmarking.cases.arm_case``) it times, in
one run and interleaved pass by pass, the known-model two-stage controller
(``backend="native"``, ``ARM_GAINS``) on the same recorded measurements with

- ``polynomial``: the case's :class:`~flexjoint.controllers.trajectories.Polynomial`
  reference (the kernel evaluates it),
- ``task-space``: :func:`flexjoint.task_space_reference` of a 2 cm line on the
  table in 2 s (a 9th-order :class:`~flexjoint.controllers.trajectories.Spline` of 401
  samples, which the kernel now evaluates from its Taylor pieces),
- ``spline in Python``: the same spline through a ``Spline`` subclass, which
  the kernel does not take (``reference.motion(t)`` in Python each tick: the
  cost before the kernel evaluated splines),

and prints a Markdown table of the medians [us] and the ratio task-space /
polynomial (issue 12 asks for <= 1.3).
"""

from __future__ import annotations

import argparse

import numpy as np

import flexjoint as fj
from flexjoint.benchmarking.cases import arm_case
from flexjoint.benchmarking.timing import record, summary, timed
from flexjoint.controllers.recipe import two_stage
from flexjoint.controllers.trajectories import Spline
from flexjoint.scenarios.constants import ARM_GAINS
from flexjoint.scenarios.table import frame_position


class PythonSpline(Spline):
    """A Spline the kernel does not evaluate (any subclass runs ``evaluate`` in Python)."""


def controllers(arm: str) -> dict[str, fj.controllers.Controller]:
    """The three native controllers of one arm (each on its own model copy)."""
    case = arm_case(arm)
    out: dict[str, fj.controllers.Controller] = {}
    for name in ("polynomial", "task-space", "spline in Python"):
        system = case.model()
        if name == "polynomial":
            ref = fj.ConstrainedReference(system, case.trajectory, 10.0, q_guess=case.q0)
        else:
            frame = system.constraints[0].frame
            p = frame_position(system.robot, frame, case.q0)
            path = fj.LinePath(p, p + np.array([0.02, 0.01, 0.0]), duration=2.0)
            ref = fj.task_space_reference(system, path, 10.0, q_start=case.q0)
            if name == "spline in Python":
                spline = ref.trajectory
                ref.trajectory = PythonSpline(
                    spline.times, spline.positions(spline.times), rest=True
                )
        out[name] = two_stage(system, ref, ARM_GAINS, backend="native")
        assert out[name].native
    return out


def bench(arm: str, ticks: int, passes: int) -> dict[str, float]:
    """Median step time [us] of each controller on ``ticks`` recorded measurements."""
    meas = record(arm_case(arm), ticks)
    ctrls = controllers(arm)
    times: dict[str, list[int]] = {k: [] for k in ctrls}
    for p in range(passes + 1):  # pass 0 warms up and is dropped
        for name, ctrl in ctrls.items():
            ctrl.reset()
            timed((ctrl.step,), meas, times[name])
            if p == 0:
                times[name] = []
    kernel = ctrls["task-space"]._native  # type: ignore[attr-defined]
    assert kernel.reference_kind == "spline"
    assert ctrls["spline in Python"]._native.reference_kind is None  # type: ignore[attr-defined]
    return {k: summary(v)["median_us"] for k, v in times.items()}


def main(argv: list[str] | None = None) -> None:
    """Print the table (``--quick``: fewer ticks and passes)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a short run")
    args = parser.parse_args(argv)
    ticks, passes = (200, 3) if args.quick else (1000, 10)
    print("| arm | polynomial [us] | task-space [us] | ratio | spline in Python [us] |")
    print("| --- | --- | --- | --- | --- |")
    for arm in ("panda", "ur5"):
        m = bench(arm, ticks, passes)
        ratio = m["task-space"] / m["polynomial"]
        print(
            f"| {arm} | {m['polynomial']:.2f} | {m['task-space']:.2f} | {ratio:.3f} | "
            f"{m['spline in Python']:.2f} |"
        )


if __name__ == "__main__":
    main()
