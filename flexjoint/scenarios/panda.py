"""Panda on a table: the tool presses 10 N while tracing a 5 cm circle (orientation held)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..controllers.base import Controller
from ..controllers.recipe import Adaptation, Robust, two_stage
from ..controllers.reference import ConstrainedReference
from ..drives import Drives
from ..loading import load_example_robot
from ..plant import Plant
from ..reduced import ConstrainedRobot
from ..robot import FlexibleJointRobot
from ..trajectories import Polynomial, Spline
from .constants import (
    ARM_GAINS,
    PANDA_ADAPTATION_GAIN,
    PANDA_CIRCLE_PERIOD,
    PANDA_CIRCLE_RADIUS,
    PANDA_DRIVES,
    PANDA_FORCE,
    PANDA_Q_START,
    arm_wrong,
)
from .table import table_under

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
) -> ConstrainedReference:
    """``q1_d``: the tcp traces a circle on the table, rest to rest, orientation held (IK)."""
    robot = system.robot
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id(PANDA_TOOL)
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


def build_panda(
    adaptive: bool = False, *, derivatives: str = "difference", backend: str = "auto"
) -> tuple[Plant, Controller, np.ndarray, dict[str, Any]]:
    """Plant, controller, x0 and metadata of ``panda-table`` (or ``panda-table-adaptive``).

    With ``adaptive`` the controller's model is wrong (``arm_wrong(7)``) and the
    controller adaptive + robust; the controller comes from
    :mod:`~flexjoint.controllers.recipe`.
    """
    truth, centre_start = panda_table()
    plant = Plant(truth, backend=backend)
    centre = centre_start + np.array([PANDA_CIRCLE_RADIUS, 0.0, 0.0])
    model_robot = panda_robot()
    if adaptive:
        model_robot = model_robot.scaled(**arm_wrong(model_robot.n))
    model, _ = panda_table(model_robot)
    ref = panda_circle_reference(model, centre)
    q0 = truth.project(PANDA_Q_START)
    x0 = plant.state(q0)
    controller = two_stage(
        model,
        ref,
        ARM_GAINS,
        adaptive=Adaptation(PANDA_ADAPTATION_GAIN) if adaptive else None,
        robust=Robust() if adaptive else None,
        derivatives=derivatives,
        backend=backend,
    )
    meta = {
        "gains": ARM_GAINS,
        "drives": {k: vars(v) for k, v in PANDA_DRIVES.items()},
        "wrong_model": adaptive,
        "adaptation_gain": PANDA_ADAPTATION_GAIN if adaptive else None,
        "true_parameters": truth.robot.inertial_parameters(),
    }
    return plant, controller, x0, meta


__all__ = ["PANDA_TOOL", "build_panda", "panda_circle_reference", "panda_robot", "panda_table"]
