"""The plant state's layout with rigid joints: ``x = (q, q', q_m, q_m')`` of size 2 n + 2 n_f.

``q``, ``q'`` have one entry per joint (n,); ``q_m``, ``q_m'`` one per flexible
joint (n_f,), in joint order: a rigid joint has no rotor state (its rotor moves
with its link, docs/rigid_joints.md). With no rigid joint this is the (4 n,)
layout of the paper's eqs. (1)-(3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexjoint.exceptions import RobotModelError
from flexjoint.model.robot import FlexibleJointRobot


@dataclass(frozen=True)
class PlantState:
    """A state split into its parts (views of one (2 n + 2 n_f,) array).

    ``q``, ``v`` are (n,) [rad, rad/s]; ``qm``, ``vm`` (n_f,) (the flexible joints' rotors).
    """

    q: np.ndarray
    v: np.ndarray
    qm: np.ndarray
    vm: np.ndarray


class StateLayout:
    """Where each part of the plant state of ``robot`` lives.

    Parameters
    ----------
    robot
        The robot (its ``flexible`` mask gives n_f).
    """

    def __init__(self, robot: FlexibleJointRobot) -> None:
        self.robot = robot
        self.n = robot.n
        self.n_flexible = robot.n_flexible
        self.size = robot.state_size
        self.flexible = robot.flexible_index
        self.rigid = robot.rigid_index
        self.mixed = robot.has_rigid

    def split(self, x: np.ndarray) -> PlantState:
        """Views ``(q, q', q_m, q_m')`` of a state (2 n + 2 n_f,)."""
        n, nf = self.n, self.n_flexible
        return PlantState(x[:n], x[n : 2 * n], x[2 * n : 2 * n + nf], x[2 * n + nf :])

    def full_state(self, x: np.ndarray) -> np.ndarray:
        """``x`` in the (4 n,) layout, a rigid joint's rotor at its link (``q_m = q_l``).

        The run log keeps this layout (docs/signals.md); with no rigid joint it is ``x``.
        """
        if not self.mixed:
            return x
        s = self.split(x)
        qm, vm = s.q.copy(), s.v.copy()
        qm[self.flexible], vm[self.flexible] = s.qm, s.vm
        return np.concatenate((s.q, s.v, qm, vm))

    def describe(self) -> str:
        """The layout in words, for messages."""
        if not self.mixed:
            return "(q, q', q_m, q_m')"
        return f"(q, q' of {self.n} joints, q_m, q_m' of the {self.n_flexible} flexible joints)"

    def rotor(self, value: np.ndarray, what: str) -> np.ndarray:
        """A rotor vector (n_f,) checked like ``q`` (shape and finiteness).

        Raises
        ------
        RobotModelError
            Wrong shape or a non-finite entry (the message names the flexible joints).
        """
        if not self.mixed:
            return self.robot.check_q(value, what)
        arr = np.asarray(value, dtype=float)
        if arr.shape != (self.n_flexible,) or not np.all(np.isfinite(arr)):
            raise RobotModelError(
                f"{what} must be {self.n_flexible} finite numbers, one per flexible joint "
                f"{list(self.robot.flexible_joints)}; got {arr}"
            )
        return arr


__all__ = ["PlantState", "StateLayout"]
