"""Benchmark the plant: one derivative evaluation and one simulated second.

Run ``python benchmarks/bench_plant.py`` (or ``--quick`` for a short run). Prints a
Markdown table of median wall times on this machine for the IRIS arm on its
circle and for Panda (fingers locked) with its hand on a plane, measured in one
run for both backends: ``Plant.derivative`` (compiled kernel / Python path), the
numpy reference ``derivative_reference`` of tests/reference/plant.py, one control
tick of ``Plant.advance`` (RK4 at 1e-4 s and dopri5), and one simulated second with
``ConstantTorque`` at 1 kHz control, RK4 with ``max_step = 1e-4`` s.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

import flexjoint as fj
from flexjoint.scenarios.constants import IRIS_Q0, IRIS_RADIUS  # docs/iris.md

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference.plant import derivative_reference  # noqa: E402  (the tests' slow reference)

PANDA_Q0 = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.6])


def iris_case(backend: str) -> tuple[fj.Plant, np.ndarray]:
    robot = fj.load_iris()
    system = fj.ConstrainedRobot(
        robot, fj.Sphere("tool", radius=IRIS_RADIUS), independent=["joint1"]
    )
    plant = fj.Plant(system, backend=backend)
    q = IRIS_Q0.copy()
    return plant, plant.state(q, system.L(q) @ np.array([0.5]))


def panda_case(backend: str) -> tuple[fj.Plant, np.ndarray]:
    robot = fj.load_example_robot("panda")
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, PANDA_Q0)
    X0 = data.oMf[robot.model.getFrameId("panda_hand_tcp")].translation.copy()
    system = fj.ConstrainedRobot(
        robot, fj.Plane("panda_hand_tcp", point=X0, normal=(0, 0, 1)), q_ref=PANDA_Q0
    )
    plant = fj.Plant(system, backend=backend)
    v = system.L(PANDA_Q0) @ np.linspace(-0.5, 0.5, system.n_free)
    return plant, plant.state(PANDA_Q0, v)


def per_call_us(fn, number: int, repeat: int) -> float:
    """Median over ``repeat`` runs of the time of one call [us]."""
    return statistics.median(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def per_second_s(plant: fj.Plant, x0: np.ndarray, duration: float, repeat: int) -> float:
    """Median wall time per simulated second [s] (run ``duration`` s, scaled)."""
    ctrl = fj.ConstantTorque(np.zeros(plant.n), kappa=plant.kappa)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fj.simulate(plant, ctrl, x0, duration, max_step=1e-4, progress=False)
        times.append(time.perf_counter() - start)
    return statistics.median(times) / duration


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, 0.1 s runs")
    args = parser.parse_args(argv)
    number, repeat = (500, 3) if args.quick else (5000, 7)
    duration, sim_repeat = (0.1, 1) if args.quick else (1.0, 3)

    rows = []
    for name, make in (("IRIS (circle)", iris_case), ("Panda (plane)", panda_case)):
        for backend in ("native", "python"):
            plant, x0 = make(backend)
            u = np.zeros(plant.n)
            fast = per_call_us(lambda p=plant, x=x0, u=u: p.derivative(x, u), number, repeat)
            ref = per_call_us(
                lambda p=plant, x=x0, u=u: derivative_reference(p, x, u), number // 5, repeat
            )
            tick = per_call_us(lambda p=plant, x=x0, u=u: p.advance(x, u, 1e-3), 50, repeat)
            tick_dp = per_call_us(
                lambda p=plant, x=x0, u=u: p.advance(x, u, 1e-3, method="dopri5"), 50, repeat
            )
            sim = per_second_s(plant, x0, duration, sim_repeat)
            rows.append((name, plant.backend, fast, ref, tick, tick_dp, sim))

    print(f"flexjoint {fj.__version__}, pin {pin.__version__}, numpy {np.__version__}")
    note = f"{duration:g} s run scaled to 1 s" if args.quick else "1 s run"
    print()
    print(
        "| robot | backend | derivative [us] | reference derivative [us] | tick RK4 [us] "
        f"| tick dopri5 [us] | 1 simulated s [s] ({note}) |"
    )
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    for name, backend, fast, ref, tick, tick_dp, sim in rows:
        print(
            f"| {name} | {backend} | {fast:.2f} | {ref:.1f} | {tick:.1f} | {tick_dp:.1f} "
            f"| {sim:.3f} |"
        )
    print()
    print("Medians; a tick is 1 ms; control at 1 kHz (ConstantTorque), RK4 with max_step 1e-4 s.")


if __name__ == "__main__":
    main()
