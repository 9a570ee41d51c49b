"""Benchmark friction and torque limits: a friction + saturating run against the clean run.

Run ``python benchmarks/bench_friction.py [--quick] [--backend native|python]``. The same
run twice, interleaved, repeated, medians: ``iris-known``'s plant, controller and start
(the clean run), and the same with link friction (``d = 0.05 N m s/rad``, ``f_c = 0.05 N m``
on both joints), motor Coulomb + Stribeck friction (``F_c = 0.05``, ``F_s = 0.08 N m``) and a
torque limit on joint 1 that the controller hits during the move (docs/friction.md). The
controller is the same object in both (its model is the clean one): the ratio is the cost
of the friction and the clipping in the plant (target <= 1.2x). A third run adds the
realistic sensors of ``iris-known-sensors`` (docs/sensors.md): a noisy, saturating run.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pinocchio as pin

import flexjoint as fj
from flexjoint.scenarios import build
from flexjoint.scenarios.iris import iris_system

FRICTION = fj.model.Friction(coulomb=0.05, static=0.08, stribeck_velocity=0.1, width=0.01)


def friction_robot(limit: float) -> fj.FlexibleJointRobot:
    """IRIS with link friction, motor friction and a torque limit on joint 1 [N m]."""
    iris = fj.load_iris()
    model = pin.Model(iris.model)
    model.damping[:] = 0.05
    model.friction[:] = 0.05
    drives = fj.Drives(
        tuple(
            (n, fj.JointDrive(d.inertia, d.damping, d.stiffness, friction=FRICTION))
            for n, d in iris.drives.joints
        )
    )
    robot = fj.FlexibleJointRobot(model, drives, name="iris-friction")
    return robot.with_torque_limits({"joint1": limit})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 s runs, 3 repeats")
    parser.add_argument("--backend", default="auto", choices=("auto", "native", "python"))
    args = parser.parse_args()
    duration, repeats = (1.0, 3) if args.quick else (4.0, 7)
    built = build("iris-known", backend=args.backend)
    clean, controller, x0 = built.plant, built.controller, built.x0
    probe = fj.simulate(clean, controller, x0, duration, progress=False)
    limit = 0.6 * float(np.max(np.abs(probe.u[:, 0])))  # joint 1 saturates during the move
    rough = fj.Plant(iris_system(friction_robot(limit)), backend=args.backend)
    sensors = build("iris-known-sensors").sensors
    runs = (
        ("clean", clean, None),
        ("friction + saturation", rough, None),
        ("friction + saturation + sensors", rough, sensors),
    )
    times: dict[str, list[float]] = {name: [] for name, _, _ in runs}
    logs = {}
    for _ in range(repeats):
        for name, plant, sensing in runs:
            start = time.perf_counter()
            logs[name] = fj.simulate(
                plant, controller, x0, duration, progress=False, sensors=sensing
            )
            times[name].append(time.perf_counter() - start)
    sat = logs["friction + saturation"].metadata["saturation"]
    medians = {k: statistics.median(v) for k, v in times.items()}
    print(f"iris-known, {duration:g} s, backend {rough.backend}, {repeats} repeats, medians")
    print("| run | median [s] | ratio |")
    print("| --- | --- | --- |")
    for name, value in medians.items():
        print(f"| {name} | {value:.4f} | {value / medians['clean']:.3f} |")
    print(
        f"joint-1 limit {limit:.3g} N m: saturated {sat['ticks'][0]} ticks "
        f"({sat['seconds'][0]:.3f} s)"
    )


if __name__ == "__main__":
    main()
