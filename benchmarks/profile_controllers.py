"""Profile ``controller.step`` on recorded measurements (pyinstrument, or cProfile).

Usage (with flexjoint installed, and pyinstrument for the default profiler)::

    python benchmarks/profile_controllers.py iris two-stage
    python benchmarks/profile_controllers.py panda adaptive-robust --cprofile

Robots: iris, ur5, panda; controllers: two-stage, adaptive-robust, rigid.
"""

from __future__ import annotations

import argparse

from flexjoint.benchmarking.cases import CONTROLLERS, ROBOTS, arm_case, iris_case
from flexjoint.benchmarking.timing import record


def main() -> None:
    """Record 200 ticks, then profile 20 passes of ``step`` over them."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("robot", choices=ROBOTS)
    p.add_argument("controller", choices=CONTROLLERS)
    p.add_argument("--passes", type=int, default=20)
    p.add_argument("--cprofile", action="store_true", help="cProfile (tottime) instead")
    args = p.parse_args()
    case = iris_case() if args.robot == "iris" else arm_case(args.robot)
    meas = record(case, 200)
    ctrl, _ = case.controller(args.controller)

    def run() -> None:
        for _ in range(args.passes):
            ctrl.reset()
            for m in meas:
                ctrl.step(m)

    run()  # warm up
    if args.cprofile:
        import cProfile
        import pstats

        prof = cProfile.Profile()
        prof.runcall(run)
        pstats.Stats(prof).sort_stats("tottime").print_stats(30)
        return
    from pyinstrument import Profiler

    prof = Profiler(interval=1e-4)
    prof.start()
    run()
    prof.stop()
    print(prof.output_text(unicode=False, color=False, show_all=False))


if __name__ == "__main__":
    main()
