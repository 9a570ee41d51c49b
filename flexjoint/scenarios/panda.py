"""Panda on a table: the tool presses 10 N while tracing a 5 cm circle (orientation held)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from flexjoint.controllers.base import Controller
from flexjoint.controllers.recipe import Adaptation, Robust, two_stage
from flexjoint.model.drives import Drives
from flexjoint.model.loading import load_example_robot
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.constants import (
    ARM_GAINS,
    PANDA_ADAPTATION_GAIN,
    PANDA_CIRCLE_PERIOD,
    PANDA_CIRCLE_RADIUS,
    PANDA_DRIVES,
    PANDA_FORCE,
    PANDA_Q_START,
    arm_wrong,
)
from flexjoint.scenarios.model_error import ModelError
from flexjoint.scenarios.table import table_under
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.taskspace import CirclePath, TaskSpaceReference, task_space_reference

#: The constrained frame: the tool centre point between the (locked) fingers.
PANDA_TOOL = "panda_hand_tcp"


def panda_robot() -> FlexibleJointRobot:
    """Panda (fingers locked) with :data:`~flexjoint.scenarios.constants.PANDA_DRIVES`."""
    return load_example_robot("panda", Drives.of(PANDA_DRIVES))


def panda_table(robot: FlexibleJointRobot | None = None) -> tuple[ConstrainedRobot, np.ndarray]:
    """Panda's ``panda_hand_tcp`` on a horizontal table through its start position.

    Returns the system and the tool's start position (3,) [m]. ``robot``
    defaults to a fresh :func:`panda_robot`; pass a separate one for a controller's model.
    """
    robot = panda_robot() if robot is None else robot
    plane, p = table_under(robot, PANDA_TOOL, PANDA_Q_START)
    return ConstrainedRobot(robot, plane, q_ref=PANDA_Q_START), p


def panda_circle_reference(
    system: ConstrainedRobot,
    centre: np.ndarray,
    period: float = PANDA_CIRCLE_PERIOD,
    samples: int = 161,
) -> TaskSpaceReference:
    """``q1_d``: the tcp traces a circle on the table, rest to rest, orientation held.

    The circle around ``centre`` (3,) [m] of radius
    :data:`~flexjoint.scenarios.constants.PANDA_CIRCLE_RADIUS` starts at
    ``centre - (r, 0, 0)`` (the start position) and runs clockwise seen from
    above over ``period`` [s]; :func:`~flexjoint.taskspace.task_space_reference`
    with ``samples`` IK samples, redundancy resolved towards ``PANDA_Q_START``.
    """
    path = CirclePath(centre, PANDA_CIRCLE_RADIUS, start_angle=np.pi, turns=-1.0, duration=period)
    return task_space_reference(
        system,
        path,
        PANDA_FORCE,
        frame=PANDA_TOOL,
        q_start=PANDA_Q_START,
        rate=(samples - 1) / period,
    )


def build_panda(
    adaptive: bool = False,
    *,
    derivatives: str = "difference",
    backend: str = "auto",
    model_error: ModelError | None = None,
    gains: Mapping[str, Any] | None = None,
    estimator: Any = None,
) -> tuple[Plant, Controller, np.ndarray, dict[str, Any]]:
    """Plant, controller, x0 and metadata of ``panda-table`` (or ``panda-table-adaptive``).

    With ``adaptive`` the controller's model is wrong (``arm_wrong(7)``) and the
    controller adaptive + robust; the controller comes from
    :mod:`~flexjoint.controllers.recipe`. ``model_error`` (a
    :class:`~flexjoint.scenarios.model_error.ModelError`) replaces the wrong model
    (known scenario too); ``gains`` (all five keys) replaces the designed gains;
    ``estimator`` is the controller's (``two_stage(..., estimator=...)``).
    """
    truth, centre_start = panda_table()
    plant = Plant(truth, backend=backend)
    centre = centre_start + np.array([PANDA_CIRCLE_RADIUS, 0.0, 0.0])
    model_robot = panda_robot()
    if model_error is not None:
        model_robot = model_robot.scaled(**model_error.keywords(model_robot.n))
    elif adaptive:
        model_robot = model_robot.scaled(**arm_wrong(model_robot.n))
    model, _ = panda_table(model_robot)
    ref = panda_circle_reference(model, centre)
    q0 = truth.project(PANDA_Q_START)
    x0 = plant.state(q0)
    controller = two_stage(
        model,
        ref,
        ARM_GAINS if gains is None else gains,
        adaptive=Adaptation(PANDA_ADAPTATION_GAIN) if adaptive else None,
        robust=Robust() if adaptive else None,
        derivatives=derivatives,
        backend=backend,
        estimator=estimator,
    )
    meta = {
        "gains": ARM_GAINS if gains is None else dict(gains),
        "drives": {k: vars(v) for k, v in PANDA_DRIVES.items()},
        "wrong_model": adaptive if model_error is None else model_error.as_dict(),
        "adaptation_gain": PANDA_ADAPTATION_GAIN if adaptive else None,
        "true_parameters": truth.robot.inertial_parameters(),
    }
    return plant, controller, x0, meta


__all__ = ["PANDA_TOOL", "build_panda", "panda_circle_reference", "panda_robot", "panda_table"]
