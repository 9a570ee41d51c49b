"""The numbers of the named scenarios and the benchmark cases, in one place.

IRIS (the paper's Section 4 arm): its geometry on the circle and the paper's
gains (docs/iris.md), the deliberately wrong model of the uncertainty study
(docs/scenario.md, parameter uncertainty) and our adaptation gain. The arms
(UR5, Panda, generated chains): gains designed per arm (``ARM_GAINS = "auto"``),
the wrong-model factors, and Panda's drives, start, circle and force on its table.

The library (:mod:`flexjoint.scenarios`), the benchmark code
(:mod:`flexjoint.benchmarking`) and the ``benchmarks/`` scripts import these;
tests/conftest.py keeps an independent copy of the IRIS values on purpose.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint.model.drives import JointDrive

# ------------------------------------------------------------------ IRIS (Section 4)
IRIS_L1 = 0.0235 / 0.1288  # a3 / a5 [m] (docs/iris.md)
IRIS_L2 = 0.2  # [m]
IRIS_Q2_STAR = np.pi / 3  # elbow angle on the circle [rad]
#: Radius of the circle the tool stays on [m] (= 0.33133054838677...).
IRIS_RADIUS = float(np.sqrt(IRIS_L1**2 + IRIS_L2**2 + 2 * IRIS_L1 * IRIS_L2 * np.cos(IRIS_Q2_STAR)))
#: Start configuration on the circle [rad].
IRIS_Q0 = np.array([-np.pi / 2, IRIS_Q2_STAR])
#: The reference: q1_d from IRIS_Q1_START to IRIS_Q1_GOAL [rad] in IRIS_MOVE_TIME [s].
IRIS_Q1_START = -np.pi / 2
IRIS_Q1_GOAL = float(np.deg2rad(10.0))
IRIS_MOVE_TIME = 2.0
#: Desired multiplier lam_d of the IRIS reference (docs/scenario.md).
IRIS_FORCE = 10.0
#: The paper's gains (docs/iris.md): per-joint vectors for the torque stage.
IRIS_GAINS: dict[str, Any] = {
    "K_lD": 2.0,
    "Lambda_l": 25.0,
    "k_I": 10.0,
    "K_tD": (0.015, 0.012),
    "Lambda_t": (20.0, 25.0),
}
#: Adaptation gain Gamma^-1 of the IRIS adaptive scenarios (our choice, see docs/results.md).
IRIS_ADAPTATION_GAIN = 0.1
#: The wrong model (docs/scenario.md, parameter uncertainty): link 1 x1.3, link 2 x0.7;
#: J_m x1.3, b_m x0.7, K_s x1.3 (``robot.scaled`` keywords).
IRIS_WRONG: dict[str, Any] = {
    "link_factors": (1.3, 0.7),
    "inertia": 1.3,
    "damping": 0.7,
    "stiffness": 1.3,
}

# ------------------------------------------------------------------------ the arms
#: Gains of the arms (Panda, the benchmark arms and chains): ``"auto"``, i.e. designed
#: for each arm, its reference and the control period by
#: :func:`~flexjoint.controllers.tuning.design.design_gains` (docs/gain_design.md).
ARM_GAINS: str = "auto"
#: The one fixed set the arms used before the gain design (notebook 02's). K_lD T / D is
#: about 9 on UR10's wrist_3 at 1 kHz (it diverges in 0.1 s), and K_tD = 0.02 with the
#: default drives (I_m / K_s = 1e-5 s^2) would put the torque-loop pole at
#: K_tD T / I_ts = 2; kept to show what the sampled-data check refuses.
FIXED_ARM_GAINS: dict[str, Any] = {
    "K_lD": 5.0,
    "Lambda_l": 10.0,
    "k_I": 5.0,
    "K_tD": 0.01,
    "Lambda_t": 30.0,
}
#: Gamma^-1 of the Panda scenario: 0.01 makes the estimate run away (NaN at about 3 s);
#: see docs/results.md.
PANDA_ADAPTATION_GAIN = 1e-3
#: Gamma^-1 of the arms' benchmark and native-step cases: they replay short recordings
#: (no closed loop), where a larger gain moves the estimate visibly.
REPLAY_ADAPTATION_GAIN = 0.01


def arm_wrong(n: int) -> dict[str, Any]:
    """The arms' wrong model (``robot.scaled`` keywords) for n joints.

    Links alternately x1.3 and x0.7 (joint 1 x1.3), drives as IRIS's: J_m x1.3,
    b_m x0.7, K_s x1.3.
    """
    factors = np.where(np.arange(n) % 2 == 0, 1.3, 0.7)
    return {"link_factors": factors, "inertia": 1.3, "damping": 0.7, "stiffness": 1.3}


# --------------------------------------------------------------------- Panda table
PANDA_Q_START = np.array([0.0, -0.2, 0.0, -2.2, 0.0, 2.0, np.pi / 4])
#: Documented Panda drives (link side): a harmonic-drive-like joint of the
#: published Panda class: larger drives on joints 1-4 than on the wrist.
PANDA_DRIVES = {
    **{
        f"panda_joint{i}": JointDrive(inertia=0.3, damping=3.0, stiffness=5000.0)
        for i in (1, 2, 3, 4)
    },
    **{
        f"panda_joint{i}": JointDrive(inertia=0.08, damping=1.0, stiffness=2000.0)
        for i in (5, 6, 7)
    },
}
PANDA_CIRCLE_RADIUS = 0.05  # [m]
PANDA_FORCE = 10.0  # desired normal force [N]
PANDA_CIRCLE_PERIOD = 4.0  # [s]

# ------------------------------------------------------------ UR5, rigid wrist
#: The rigid joints of ``ur5-rigid-wrist`` (docs/rigid_joints.md); the others are flexible.
UR5_RIGID_JOINTS = ("wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
UR5_Q_START = np.array([0.3, -1.2, 1.4, -1.6, -1.4, 0.4])  # [rad], tool0 pointing down-ish
UR5_CIRCLE_RADIUS = 0.05  # [m]
UR5_FORCE = 10.0  # desired normal force [N]
UR5_CIRCLE_PERIOD = 3.0  # [s]

__all__ = [
    "ARM_GAINS",
    "FIXED_ARM_GAINS",
    "IRIS_ADAPTATION_GAIN",
    "IRIS_FORCE",
    "IRIS_GAINS",
    "IRIS_L1",
    "IRIS_L2",
    "IRIS_MOVE_TIME",
    "IRIS_Q0",
    "IRIS_Q1_GOAL",
    "IRIS_Q1_START",
    "IRIS_Q2_STAR",
    "IRIS_RADIUS",
    "IRIS_WRONG",
    "PANDA_ADAPTATION_GAIN",
    "PANDA_CIRCLE_PERIOD",
    "PANDA_CIRCLE_RADIUS",
    "PANDA_DRIVES",
    "PANDA_FORCE",
    "PANDA_Q_START",
    "REPLAY_ADAPTATION_GAIN",
    "UR5_CIRCLE_PERIOD",
    "UR5_CIRCLE_RADIUS",
    "UR5_FORCE",
    "UR5_Q_START",
    "UR5_RIGID_JOINTS",
    "arm_wrong",
]
