"""The robots and controllers that ``flexjoint bench`` times, built with the recipe.

A :class:`Case` is a robot on a constraint: the true plant and start state, and
fresh controllers (:meth:`Case.controller`), each on its own model
(:meth:`Case.model`) through :mod:`~flexjoint.controllers.recipe`. IRIS on its
circle (:func:`iris_case`), UR5 and Panda with a plane under the tool
(:func:`arm_case`), any arm on its any-arm scenario (:func:`any_arm_case`), and
generated n-joint chains (:func:`chain_case`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from flexjoint.controllers.base import Controller
from flexjoint.controllers.recipe import Adaptation, Robust, rigid_baseline, two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial, Trajectory
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.exceptions import ControllerError
from flexjoint.model.drives import Drives, JointDrive
from flexjoint.model.loading import load_example_robot, load_iris, load_urdf
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.constants import (
    FIXED_ARM_GAINS,
    IRIS_ADAPTATION_GAIN,
    IRIS_FORCE,
    IRIS_GAINS,
    IRIS_Q0,
    IRIS_WRONG,
    REPLAY_ADAPTATION_GAIN,
    arm_wrong,
)
from flexjoint.scenarios.iris import iris_system, iris_trajectory
from flexjoint.scenarios.table import table_under
from flexjoint.system.constrained_robot import ConstrainedRobot

CONTROLLERS: tuple[str, ...] = ("two-stage", "adaptive-robust", "rigid")
ROBOTS: tuple[str, ...] = ("iris", "ur5", "panda")
ARMS: dict[str, tuple[str, tuple[float, ...]]] = {  # constrained frame, start configuration
    "panda": ("panda_hand_tcp", (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)),
    "ur5": ("tool0", (0.0, -1.2, 1.5, -1.9, -1.57, 0.3)),
}
#: lam_d of every case's reference.
FORCE = IRIS_FORCE


class Case:
    """A robot to benchmark: true plant, start state x0, and fresh controllers.

    Parameters
    ----------
    name
        Row label.
    load
        ``load()`` gives a fresh robot (the plant's, and each controller's own model).
    system
        ``system(robot)``: that robot on its constraint (a :class:`ConstrainedRobot`).
    q_start
        Start configuration (n,) [rad], projected onto the constraint.
    gains
        Mapping ``K_lD, Lambda_l, k_I, K_tD, Lambda_t`` (see :class:`~flexjoint.controllers.Gains`),
        or ``"auto"``: designed once for the true arm, its reference and a 1 ms period
        (:func:`~flexjoint.controllers.tuning.design.design_gains`); :attr:`gains` then holds them.
    wrong
        ``robot.scaled`` keywords of the wrong (adaptive) model.
    adaptation_gain
        ``Gamma^-1`` of the adaptive controller.
    trajectory
        ``trajectory(q1_start)``: the reference of the independent joints from their start [rad].
    timing_only
        Build the two-stage controllers with ``allow_unstable_gains=True``: for the
        generated chains of the scaling rows, which time the step's cost only (their
        light tip links fail the sampled-loop check on the wrong model).
    """

    def __init__(
        self,
        name: str,
        load: Callable[[], FlexibleJointRobot],
        system: Callable[[FlexibleJointRobot], ConstrainedRobot],
        q_start: np.ndarray,
        gains: Mapping[str, Any] | str,
        wrong: Mapping[str, Any],
        adaptation_gain: float,
        trajectory: Callable[[np.ndarray], Trajectory],
        timing_only: bool = False,
    ) -> None:
        self.name, self._load, self._system = name, load, system
        self.timing_only = bool(timing_only)
        self.gains, self.wrong, self.adaptation_gain = gains, wrong, adaptation_gain
        truth = system(load())
        self.plant = Plant(truth)
        self.q0 = truth.project(np.asarray(q_start, dtype=float))
        self.x0 = self.plant.state(self.q0)
        self.n, self.kappa = truth.n, truth.kappa
        self.trajectory = trajectory(self.q0[truth.independent])
        if isinstance(gains, str):  # "auto": designed once, on the true arm and its reference
            designed = design_gains(truth, 1e-3, reference=self.reference(truth))
            self.gains = designed.as_dict()

    def model(self, wrong: bool = False) -> ConstrainedRobot:
        """A fresh controller's model: its own robot on the constraint, never the plant's object.

        With ``wrong`` the robot is scaled by ``self.wrong`` (``robot.scaled`` keywords).
        """
        robot = self._load()
        return self._system(robot.scaled(**self.wrong) if wrong else robot)

    def reference(self, system: ConstrainedRobot) -> ConstrainedReference:
        """The case's reference on ``system`` (a controller's model), ``lam_d`` = :data:`FORCE`."""
        return ConstrainedReference(system, self.trajectory, FORCE, q_guess=self.q0)

    def controller(self, kind: str, backend: str = "auto") -> tuple[Controller, ConstrainedRobot]:
        """A fresh controller of ``kind`` (one of :data:`CONTROLLERS`) and its model.

        ``"two-stage"``: (17) + (20), known model; ``"adaptive-robust"``: (25) + (28)
        with law (40) on the wrong model; ``"rigid"``: the rigid baseline fed link
        angles. ``backend`` goes to the controller (``"python"``: the reference step).
        """
        system = self.model(wrong=kind == "adaptive-robust")
        ctrl: Controller
        if kind == "two-stage":
            ctrl = two_stage(
                system,
                self.reference,
                self.gains,
                backend=backend,
                allow_unstable_gains=self.timing_only,
            )
        elif kind == "adaptive-robust":
            ctrl = two_stage(
                system,
                self.reference,
                self.gains,
                adaptive=Adaptation(self.adaptation_gain),
                robust=Robust("per-parameter"),
                backend=backend,
                allow_unstable_gains=self.timing_only,
            )
        elif kind == "rigid":
            ctrl = rigid_baseline(system, self.reference, self.gains, backend=backend)
        else:
            raise ControllerError(f"unknown controller kind {kind!r}; use one of {CONTROLLERS}")
        return ctrl, system


def iris_case() -> Case:
    """IRIS on its circle (docs/iris.md, docs/scenario.md) with the paper's gains."""
    return Case(
        "iris",
        load_iris,
        iris_system,
        IRIS_Q0,
        IRIS_GAINS,
        IRIS_WRONG,
        IRIS_ADAPTATION_GAIN,
        lambda q1: iris_trajectory(),
    )


def plane_case(
    name: str,
    load: Callable[[], FlexibleJointRobot],
    frame: str,
    q_start: Sequence[float],
    gains: Mapping[str, Any] | str = "auto",
    timing_only: bool = False,
) -> Case:
    """``frame`` on the horizontal plane through its position at ``q_start``; q^1 moves 0.1 rad.

    ``gains``: ``"auto"`` (designed for the arm and the period, controllers.design) or a
    mapping of ``K_lD, Lambda_l, k_I, K_tD, Lambda_t``.
    """
    q0 = np.asarray(q_start, dtype=float)
    probe = load()
    plane, _ = table_under(probe, frame, q0)
    return Case(
        name,
        load,
        lambda r: ConstrainedRobot(r, plane, q_ref=q0),
        q0,
        gains,
        arm_wrong(probe.n),
        REPLAY_ADAPTATION_GAIN,
        lambda q1: Polynomial(q1, q1 + 0.1, 2.0),
        timing_only,
    )


def arm_case(name: str, gains: Mapping[str, Any] | str = "auto") -> Case:
    """UR5 or Panda (fingers locked, default drives) on a plane through its tool point."""
    frame, q = ARMS[name]
    return plane_case(name, lambda: load_example_robot(name), frame, q, gains)


def any_arm_case(arm: str, repair_inertia: bool = False) -> Case:
    """Any arm (example-robot-data name or URDF path) on its any-arm scenario's surface.

    ``repair_inertia``: a URDF's unphysical inertias repaired (docs/your_own_arm.md).

    The tool, start, surface, partition, motion and designed gains of
    :func:`~flexjoint.scenarios.any_arm.arm_scenario`; the reference presses
    :data:`FORCE` from the start (no ramp). ``timing_only``: the wrong-model
    (adaptive-robust) controller is built even if its gain check fails.
    """
    from pathlib import Path

    from flexjoint.scenarios.any_arm import arm_scenario, load_arm
    from flexjoint.scenarios.arm_tool import pick_tool

    built = arm_scenario(arm, repair_inertia=repair_inertia)
    meta, truth = built.metadata, built.plant.system
    constraints, independent = truth.constraints, truth.independent.tolist()
    motion, duration = np.asarray(meta["motion"]), built.duration

    def load() -> FlexibleJointRobot:
        robot = load_arm(arm, repair_inertia=repair_inertia)
        pick_tool(robot)  # the same choice; re-adds a frame the scenario added
        return robot

    return Case(
        Path(arm).name if arm.endswith(".urdf") else arm,
        load,
        lambda r: ConstrainedRobot(r, constraints, independent=independent),
        np.asarray(meta["q0"]),
        meta["gains"],
        arm_wrong(truth.n),
        REPLAY_ADAPTATION_GAIN,
        lambda q1: Polynomial(q1, q1 + motion, duration, order=9),
        timing_only=True,
    )


def chain_urdf(n: int, length: float = 0.08, mass: float = 0.3) -> str:
    """URDF of an n-joint chain: rods of ``length`` [m], ``mass`` [kg] along x, axes z, y, z, ..."""
    ixx, iyy = 1e-4 * mass, mass * length**2 / 12 + 1e-4 * mass
    parts = [f'<robot name="chain{n}"><link name="l-1"/>']
    for i in range(n):
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{iyy}" ixy="0" ixz="0" iyz="0"/></inertial>'
            f'</link><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child '
            f'link="l{i}"/><origin xyz="{length if i else 0} 0 0"/><axis xyz="0 {i % 2} '
            f'{1 - i % 2}"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>'
        )
    parts.append(
        f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="l{n - 1}"/>'
        f'<child link="tip"/><origin xyz="{length} 0 0"/></joint></robot>'
    )
    return "".join(parts)


def chain_case(n: int) -> Case:
    """The generated n-joint chain, one :class:`JointDrive` per joint, a plane on its tip."""
    text = chain_urdf(n)
    drives = Drives.uniform([f"j{i}" for i in range(n)], JointDrive(0.02, 0.2, 2000.0))
    q = 0.3 * np.sin(1.0 + np.arange(n))

    def load() -> FlexibleJointRobot:
        return load_urdf(text, drives, name=f"chain{n}")

    # timing only: the fixed arm gains (design_gains finds none with margin 2 for the
    # lightest links of the longest chains at 1 kHz)
    return plane_case(f"chain-{n}", load, "tip", q, FIXED_ARM_GAINS, timing_only=True)


__all__ = [
    "ARMS",
    "CONTROLLERS",
    "FORCE",
    "ROBOTS",
    "Case",
    "any_arm_case",
    "arm_case",
    "chain_case",
    "chain_urdf",
    "iris_case",
    "plane_case",
]
