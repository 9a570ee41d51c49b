"""A model's link accelerations and constraint multipliers at a state: the KKT system of (1), (8).

Used by the model-based filter of :mod:`flexjoint.estimation` (its prediction and
its model of the force).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.system.constrained_robot import ConstrainedRobot


def model_dynamics(
    system: ConstrainedRobot, data: Any, q: np.ndarray, dq: np.ndarray, tau_s: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``q_l''`` (n,) [rad/s^2] and ``lambda`` (kappa,) of ``system``'s model at a state.

    The link dynamics (1) with the contact force (8),
    ``D q_l'' + C q_l' + G = tau_s - tau_fl(q_l') + J_c^T lambda``, and the constraint
    held at the acceleration level, ``J_c q_l'' = J_c L' q^1'`` (so ``q_l''`` is the one
    of (15), since ``J_c L = 0``): Pinocchio's KKT solve, as the motion stages'
    :meth:`~flexjoint.controllers.motion.ConstrainedMotionStage.link_acceleration`
    does. ``data`` is a ``pin.Data`` of ``system.robot.model``; without constraints, ABA.
    """
    robot = system.robot
    model = robot.model
    if robot.has_link_friction:  # the model's link equation has tau_s - tau_fl(q')
        tau_s = tau_s - robot.link_friction(dq)
    if system.kappa == 0:
        return np.array(pin.aba(model, data, q, dq, tau_s)), np.zeros(0)
    J, _, _, Ld = system.reduced_kinematics(q, dq)
    gamma = -(J @ (Ld @ dq[system.independent]))
    ddq = np.array(pin.forwardDynamics(model, data, q, dq, tau_s, J, gamma))
    return ddq, data.lambda_c.copy()


__all__ = ["model_dynamics"]
