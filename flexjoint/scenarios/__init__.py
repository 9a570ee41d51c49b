"""Named, documented scenarios: the paper's Section 4 on IRIS, and Panda on a table.

Each scenario builds a fresh plant (the truth), a controller with its *own*
model (a separate robot object; wrong by SPEC 4.1 where the scenario says
so), and the initial state. ``flexjoint scenarios`` lists them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .constraints import Plane, Sphere
from .controllers.base import Controller
from .controllers.gains import MotionGains, TorqueGains
from .controllers.motion import (
    AdaptiveMotionController,
    ConstrainedMotionController,
    RigidMotionController,
)
from .controllers.reference import ConstrainedReference
from .controllers.rigid import RigidBaselineController
from .controllers.torque import JointTorqueController, RobustTorqueController
from .controllers.two_stage import TwoStageController
from .drives import Drives, JointDrive
from .exceptions import ScenarioError
from .loading import load_example_robot, load_iris
from .plant import Plant
from .reduced import ConstrainedRobot
from .robot import FlexibleJointRobot
from .trajectories import Polynomial, Spline

# ------------------------------------------------------------------ IRIS (Section 4)
IRIS_L1 = 0.0235 / 0.1288  # a3 / a5 [m]
IRIS_L2 = 0.2  # [m]
IRIS_Q2_STAR = np.pi / 3  # elbow angle on the circle [rad]
IRIS_RADIUS = float(np.sqrt(IRIS_L1**2 + IRIS_L2**2 + 2 * IRIS_L1 * IRIS_L2 * np.cos(IRIS_Q2_STAR)))
IRIS_Q0 = np.array([-np.pi / 2, IRIS_Q2_STAR])
IRIS_GAINS: dict[str, Any] = {
    "K_lD": 2.0,
    "Lambda_l": 25.0,
    "k_I": 10.0,
    "K_tD": (0.015, 0.012),
    "Lambda_t": (20.0, 25.0),
}
#: Adaptation gain Gamma^-1 of the IRIS adaptive scenarios (our choice, see docs/results.md).
IRIS_ADAPTATION_GAIN = 0.1
#: SPEC 4.1: link 1 x1.3, link 2 x0.7; J_m x1.3, b_m x0.7, K_s x1.3.
IRIS_WRONG: dict[str, Any] = {
    "link_factors": (1.3, 0.7),
    "inertia": 1.3,
    "damping": 0.7,
    "stiffness": 1.3,
}


def iris_system(robot: FlexibleJointRobot | None = None) -> ConstrainedRobot:
    """IRIS on its circle (SPEC 3): a sphere of radius r about joint 1 on frame ``tool``."""
    robot = load_iris() if robot is None else robot
    return ConstrainedRobot(robot, Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS), q_ref=IRIS_Q0)


def iris_reference(system: ConstrainedRobot, order: int = 5) -> ConstrainedReference:
    """``q1_d``: -90 deg to 10 deg over 2 s (quintic by default), ``lambda_d = 10``."""
    traj = Polynomial([-np.pi / 2], [np.deg2rad(10.0)], 2.0, order=order)
    return ConstrainedReference(system, traj, 10.0, q_guess=IRIS_Q0)


@dataclass(frozen=True)
class Built:
    """A ready-to-run scenario: plant, controller, initial state, duration, metadata."""

    plant: Plant
    controller: Controller
    x0: np.ndarray
    duration: float
    metadata: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Scenario:
    """A named scenario.

    Attributes
    ----------
    name
        CLI name.
    description
        One line.
    duration
        Default simulated time [s].
    figure
        The paper figure it corresponds to ("" if none).
    builder
        ``builder(**options) -> (plant, controller, x0, metadata)``.
    """

    name: str
    description: str
    duration: float
    figure: str
    builder: Callable[..., tuple[Plant, Controller, np.ndarray, dict[str, Any]]]

    def build(self, duration: float | None = None, **options: Any) -> Built:
        """Build fresh objects (``duration`` overrides the default).

        ``options`` go to the builder: IRIS scenarios take ``derivatives``
        (``"difference"`` or ``"model"``), ``order`` (5 or 9, the reference) and,
        for the adaptive ones, ``adaptation_gain`` and ``base`` (base parameters);
        Panda scenarios take ``derivatives``. Every scenario takes ``backend``
        (``"auto"``, ``"native"`` or ``"python"``) for its plant and controller.
        """
        try:
            plant, controller, x0, meta = self.builder(**options)
        except TypeError as exc:
            if "unexpected keyword argument" not in str(exc):
                raise
            raise ScenarioError(
                f"scenario {self.name!r} does not take option(s) {sorted(options)}: {exc}"
            ) from None
        T = self.duration if duration is None else float(duration)
        if not T > 0:
            raise ScenarioError(f"duration must be > 0 [s], got {duration!r}")
        meta = {
            "scenario": self.name,
            "description": self.description,
            "figure": self.figure,
            **meta,
        }
        return Built(plant, controller, x0, T, meta)


def _iris(
    kind: str,
    *,
    derivatives: str = "difference",
    order: int = 5,
    adaptation_gain: float = IRIS_ADAPTATION_GAIN,
    base: bool = False,
    backend: str = "auto",
):
    truth = iris_system()
    plant = Plant(truth, backend=backend)
    x0 = plant.state(IRIS_Q0)
    wrong = kind in ("nonadaptive", "adaptive-robust", "adaptive-robust-single")
    model_robot = load_iris()
    if wrong:
        w = IRIS_WRONG
        model_robot = model_robot.scaled(
            w["link_factors"], w["inertia"], w["damping"], w["stiffness"]
        )
    model = iris_system(model_robot)
    ref = iris_reference(model, order)
    g = IRIS_GAINS
    mg = MotionGains.make(2, 1, g["K_lD"], g["Lambda_l"], g["k_I"])
    tg = TorqueGains.make(2, g["K_tD"], g["Lambda_t"])
    meta: dict[str, Any] = {
        "gains": g,
        "wrong_model": IRIS_WRONG if wrong else None,
        "derivatives": derivatives,
        "trajectory_order": order,
    }
    controller: Controller
    if kind in ("rigid-link", "rigid-rotor"):
        controller = RigidBaselineController(
            RigidMotionController(model, ref, mg),
            "link" if kind == "rigid-link" else "rotor",
            backend=backend,
        )
    else:
        motion: ConstrainedMotionController
        if kind.startswith("adaptive"):
            motion = AdaptiveMotionController(
                model, ref, mg, adaptation_gain, base=base, q_ref=IRIS_Q0
            )
            meta.update(adaptation_gain=adaptation_gain, base_parameters=base)
            law = "single" if kind.endswith("single") else "per-parameter"
            torque: JointTorqueController = RobustTorqueController(model_robot, tg, law=law)
            meta.update(
                robust_law=law, rho="0.5 |P_t_hat| (per component) or 0.5 ||P_t_hat||", epsilon=0.3
            )
        else:
            motion = ConstrainedMotionController(model, ref, mg)
            torque = JointTorqueController(model_robot, tg)
        controller = TwoStageController(motion, torque, derivatives=derivatives, backend=backend)
    meta["true_parameters"] = truth.robot.inertial_parameters()
    return plant, controller, x0, meta


# ---------------------------------------------------------------------- Panda table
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
PANDA_GAINS: dict[str, Any] = {
    "K_lD": 5.0,
    "Lambda_l": 10.0,
    "k_I": 5.0,
    "K_tD": 0.01,
    "Lambda_t": 30.0,
}
#: Gamma^-1 for Panda: 0.01 makes the estimate run away (NaN at about 3 s); see docs/results.md.
PANDA_ADAPTATION_GAIN = 1e-3
PANDA_CIRCLE_RADIUS = 0.05  # [m]
PANDA_FORCE = 10.0  # desired normal force [N]


def panda_robot() -> FlexibleJointRobot:
    """Panda (fingers locked) with :data:`PANDA_DRIVES`."""
    return load_example_robot("panda", Drives.of(PANDA_DRIVES))


def panda_table(robot: FlexibleJointRobot | None = None) -> tuple[ConstrainedRobot, np.ndarray]:
    """Panda's ``panda_hand_tcp`` on a horizontal table through its start position."""
    import pinocchio as pin

    robot = panda_robot() if robot is None else robot
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, PANDA_Q_START)
    p = data.oMf[robot.frame_id("panda_hand_tcp")].translation.copy()
    system = ConstrainedRobot(
        robot, Plane("panda_hand_tcp", p, (0.0, 0.0, 1.0)), q_ref=PANDA_Q_START
    )
    return system, p


def panda_circle_reference(
    system: ConstrainedRobot, centre: np.ndarray, period: float = 4.0, samples: int = 161
) -> ConstrainedReference:
    """``q1_d``: the tcp traces a circle on the table, rest to rest, orientation held (IK)."""
    import pinocchio as pin

    robot = system.robot
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id("panda_hand_tcp")
    pin.framesForwardKinematics(model, data, PANDA_Q_START)
    R0 = data.oMf[fid].rotation.copy()
    s_of_t = Polynomial([0.0], [1.0], period, order=9)
    times = np.linspace(0.0, period, samples)
    q = PANDA_Q_START.copy()
    out = []
    start = centre - np.array([PANDA_CIRCLE_RADIUS, 0.0, 0.0])
    for t in times:
        th = 2 * np.pi * s_of_t.evaluate(float(t))[0, 0]
        target = start + PANDA_CIRCLE_RADIUS * np.array([1 - np.cos(th), np.sin(th), 0.0])
        for _ in range(50):
            pin.framesForwardKinematics(model, data, q)
            M = data.oMf[fid]
            err = np.concatenate([target - M.translation, pin.log3(R0 @ M.rotation.T)])
            if np.max(np.abs(err)) < 1e-12:
                break
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
            q = q + J.T @ np.linalg.solve(J @ J.T + 1e-12 * np.eye(6), err)
        out.append(q[system.independent].copy())
    return ConstrainedReference(system, Spline(times, np.array(out)), PANDA_FORCE, q_guess=q)


def _panda(adaptive: bool = False, *, derivatives: str = "difference", backend: str = "auto"):
    truth, centre_start = panda_table()
    plant = Plant(truth, backend=backend)
    centre = centre_start + np.array([PANDA_CIRCLE_RADIUS, 0.0, 0.0])
    model_robot = panda_robot()
    if adaptive:
        model_robot = model_robot.scaled([1.3, 0.7] * 3 + [1.3], 1.3, 0.7, 1.3)
    model, _ = panda_table(model_robot)
    ref = panda_circle_reference(model, centre)
    g = PANDA_GAINS
    mg = MotionGains.make(7, 1, g["K_lD"], g["Lambda_l"], g["k_I"])
    tg = TorqueGains.make(7, g["K_tD"], g["Lambda_t"])
    q0 = truth.project(PANDA_Q_START)
    x0 = plant.state(q0)
    motion: ConstrainedMotionController
    if adaptive:
        motion = AdaptiveMotionController(model, ref, mg, PANDA_ADAPTATION_GAIN)
        torque: JointTorqueController = RobustTorqueController(model_robot, tg)
    else:
        motion = ConstrainedMotionController(model, ref, mg)
        torque = JointTorqueController(model_robot, tg)
    controller = TwoStageController(motion, torque, derivatives=derivatives, backend=backend)
    meta = {
        "gains": g,
        "drives": {k: vars(v) for k, v in PANDA_DRIVES.items()},
        "wrong_model": adaptive,
        "adaptation_gain": PANDA_ADAPTATION_GAIN if adaptive else None,
        "true_parameters": truth.robot.inertial_parameters(),
    }
    return plant, controller, x0, meta


SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in [
        Scenario(
            "iris-known",
            "IRIS, all parameters known: two-stage (17) + (20)",
            5.0,
            "Fig. 3",
            lambda **o: _iris("known", **o),
        ),
        Scenario(
            "iris-nonadaptive",
            "IRIS, wrong model (SPEC 4.1), no adaptation, no robust term",
            10.0,
            "Fig. 6",
            lambda **o: _iris("nonadaptive", **o),
        ),
        Scenario(
            "iris-adaptive-robust",
            "IRIS, wrong model: adaptive (25),(31) + robust (28),(40)",
            10.0,
            "Figs. 4-5",
            lambda **o: _iris("adaptive-robust", **o),
        ),
        Scenario(
            "iris-adaptive-robust-single",
            "IRIS, wrong model: adaptive (25),(31) + robust (28) with the single bound (30)",
            10.0,
            "Figs. 4-5 (law 30)",
            lambda **o: _iris("adaptive-robust-single", **o),
        ),
        Scenario(
            "iris-rigid-link",
            "IRIS, rigid-model controller fed link angles",
            5.0,
            "Fig. 7",
            lambda **o: _iris("rigid-link", **o),
        ),
        Scenario(
            "iris-rigid-rotor",
            "IRIS, rigid-model controller fed rotor angles",
            5.0,
            "Fig. 8",
            lambda **o: _iris("rigid-rotor", **o),
        ),
        Scenario(
            "panda-table",
            "Panda pressing 10 N on a table while tracing a 5 cm circle, known",
            5.0,
            "",
            lambda **o: _panda(False, **o),
        ),
        Scenario(
            "panda-table-adaptive",
            "Panda on the table with a wrong model: adaptive + robust",
            5.0,
            "",
            lambda **o: _panda(True, **o),
        ),
    ]
}
IRIS_SCENARIOS: tuple[str, ...] = tuple(n for n in SCENARIOS if n.startswith("iris-"))


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``, or a :class:`ScenarioError` listing the known ones."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ScenarioError(
            f"unknown scenario {name!r}; known scenarios are {sorted(SCENARIOS)} "
            "(see `flexjoint scenarios`)"
        ) from None


def build(name: str, duration: float | None = None, **options: Any) -> Built:
    """Build the named scenario (see :data:`SCENARIOS`)."""
    return get_scenario(name).build(duration, **options)


__all__ = [
    "IRIS_ADAPTATION_GAIN",
    "IRIS_GAINS",
    "IRIS_Q0",
    "IRIS_RADIUS",
    "IRIS_SCENARIOS",
    "PANDA_DRIVES",
    "SCENARIOS",
    "Built",
    "Scenario",
    "build",
    "get_scenario",
    "iris_reference",
    "iris_system",
    "panda_table",
]
