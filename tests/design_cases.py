"""Arms to pin the gain design on (tests/test_design_pinned.py, benchmarks/bench_design.py).

Each case is built by hand (no scenario's start choice): the arm of example-robot-data
with the generic drive on every joint (I_m 0.05 kg m^2, B_m 0.5 N m s/rad, K_s 5000 N m/rad,
as at deec800: not scaled to the arm), the tool on a table through it at a fixed start, the free
joints moving by 0.1 rad over 3 s while the force ramps to 10 N.
"""

from __future__ import annotations

import numpy as np

import flexjoint as fj
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.scenarios.table import table_under

#: The drive of every joint (the generic drive of deec800).
DRIVE = fj.JointDrive(0.05, 0.5, 5000.0)
#: arm -> (tool frame, start (n,) [rad])
CASES: dict[str, tuple[str, tuple[float, ...]]] = {
    "panda": ("panda_hand_tcp", (0.0, 0.0, 0.0, -0.37, 0.0, 0.36, 0.0)),
    "xarm7": ("link_eef", (0.0, 0.0, 0.0, 0.22, 0.0, 0.0, 0.0)),
    "kinova": ("j2s6s200_end_effector", (0.0, 1.285, 0.894, 0.0, 1.047, 0.0)),
    "ur10": ("tool0", (0.5, -1.0, 1.0, -1.0, 1.0, 0.5)),
}


def design_case(name: str) -> tuple[fj.ConstrainedRobot, ConstrainedReference, np.ndarray]:
    """The system, the reference and the start of the case ``name``."""
    tool, start = CASES[name]
    names = fj.load_example_robot(name).joint_names
    robot = fj.load_example_robot(name, fj.Drives.uniform(names, DRIVE))
    q0 = np.array(start)
    plane, _ = table_under(robot, tool, q0)
    system = fj.ConstrainedRobot(robot, plane, q_ref=q0)
    q0 = system.project(q0)
    q1 = q0[system.independent]
    ramp = Polynomial([0.0], [10.0], 0.5, order=9)
    motion = Polynomial(q1, q1 + 0.1, 3.0, order=9)
    return system, ConstrainedReference(system, motion, ramp, q_guess=q0), q0
