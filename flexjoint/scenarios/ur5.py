"""UR5 with a rigid wrist on a table: the tool presses 10 N while tracing a 5 cm circle.

The shoulder and elbow joints are flexible (the default drives of
:func:`~flexjoint.model.robot.default_drive`); ``wrist_1..3`` are rigid, their rotors
riding on their joints (docs/rigid_joints.md). The gains are designed for the
mixed arm (:func:`~flexjoint.controllers.tuning.design.design_gains`): the torque stage
acts on the three flexible joints only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint.controllers.base import Controller
from flexjoint.controllers.recipe import two_stage
from flexjoint.model.loading import load_example_robot
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.constants import (
    ARM_GAINS,
    UR5_CIRCLE_PERIOD,
    UR5_CIRCLE_RADIUS,
    UR5_FORCE,
    UR5_Q_START,
    UR5_RIGID_JOINTS,
)
from flexjoint.scenarios.table import table_under
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.taskspace import CirclePath, TaskSpaceReference, task_space_reference

#: The constrained frame: UR5's tool flange.
UR5_TOOL = "tool0"


def ur5_rigid_wrist_robot() -> FlexibleJointRobot:
    """UR5 with default drives, ``wrist_1..3`` rigid (:data:`UR5_RIGID_JOINTS`)."""
    robot = load_example_robot("ur5")
    return robot.with_drives(robot.drives.with_rigid(UR5_RIGID_JOINTS))


def ur5_table(robot: FlexibleJointRobot | None = None) -> tuple[ConstrainedRobot, np.ndarray]:
    """UR5's ``tool0`` on a horizontal table through its start position.

    Returns the system and the tool's start position (3,) [m]; ``robot`` defaults
    to a fresh :func:`ur5_rigid_wrist_robot` (pass a separate one for a model).
    """
    robot = ur5_rigid_wrist_robot() if robot is None else robot
    plane, p = table_under(robot, UR5_TOOL, UR5_Q_START)
    return ConstrainedRobot(robot, plane, q_ref=UR5_Q_START), p


def ur5_circle_reference(system: ConstrainedRobot, centre: np.ndarray) -> TaskSpaceReference:
    """``q1_d``: ``tool0`` traces a circle on the table, rest to rest, orientation held.

    Radius :data:`UR5_CIRCLE_RADIUS` around ``centre`` (3,) [m], starting at
    ``centre - (r, 0, 0)``, once over :data:`UR5_CIRCLE_PERIOD`, pressing :data:`UR5_FORCE`.
    """
    path = CirclePath(
        centre, UR5_CIRCLE_RADIUS, start_angle=np.pi, turns=-1.0, duration=UR5_CIRCLE_PERIOD
    )
    return task_space_reference(
        system, path, UR5_FORCE, frame=UR5_TOOL, q_start=UR5_Q_START, rate=40.0
    )


def build_ur5_rigid_wrist(
    *, derivatives: str = "difference", backend: str = "auto"
) -> tuple[Plant, Controller, np.ndarray, dict[str, Any]]:
    """Plant, controller, x0 and metadata of ``ur5-rigid-wrist`` (known model)."""
    truth, start = ur5_table()
    plant = Plant(truth, backend=backend)
    model, _ = ur5_table(ur5_rigid_wrist_robot())
    ref = ur5_circle_reference(model, start + np.array([UR5_CIRCLE_RADIUS, 0.0, 0.0]))
    x0 = plant.state(truth.project(UR5_Q_START))
    controller = two_stage(model, ref, ARM_GAINS, derivatives=derivatives, backend=backend)
    meta = {
        "gains": ARM_GAINS,
        "rigid_joints": list(UR5_RIGID_JOINTS),
        "wrong_model": False,
        "true_parameters": truth.robot.inertial_parameters(),
    }
    return plant, controller, x0, meta


__all__ = ["UR5_TOOL", "build_ur5_rigid_wrist", "ur5_circle_reference", "ur5_rigid_wrist_robot"]
