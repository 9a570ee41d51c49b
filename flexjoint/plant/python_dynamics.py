"""The Python path of the plant's dynamics: eqs. (1)-(3) with (8) through Pinocchio.

:class:`PythonDynamics` is the part of :class:`~flexjoint.plant.plant.Plant` that the
compiled kernel stands in for (the plant sets its attributes); the tests pin the two to
rounding.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.model.saturation import applied_torque
from flexjoint.plant.state_layout import PlantState


class PythonDynamics:
    """The link accelerations, the state derivative and the motor torques in Python."""

    n: int
    n_flexible: int
    kappa: int
    stabilization: float
    robot: Any
    system: Any
    torque_limit: np.ndarray
    _model: Any
    _data: Any
    _f: np.ndarray
    _r: np.ndarray
    _mixed: bool
    _K: np.ndarray
    _Bm: np.ndarray
    _Bm_rigid: np.ndarray
    _Im_inv: np.ndarray
    _limited: bool

    split: Callable[[np.ndarray], PlantState]  # the plant's methods
    derivative: Callable[[np.ndarray, np.ndarray], np.ndarray]

    def _joint_torque(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """:meth:`flexjoint.plant.plant.Plant.joint_torque` for the motor torque ``u`` (n,).

        ``u`` after limits and friction.
        """
        s = self.split(x)
        tau_s = self._K * (s.qm - s.q[self._f])
        tau = np.empty(self.n)
        tau[self._f] = tau_s
        tau[self._r] = u[self._r] - self._Bm_rigid * s.v[self._r]
        return tau

    def _accelerations(self, q: np.ndarray, v: np.ndarray, tau_s: np.ndarray) -> np.ndarray:
        """q_l'' (n,) (a view into Pinocchio's data); lambda is left in ``data.lambda_c``."""
        model, data = self._model, self._data
        if self.robot.has_link_friction:  # URDF <dynamics>: tau_s - d q' - f_c tanh(q'/w)
            tau_s = tau_s - self.robot.link_friction(v)
        if self.kappa == 0:  # no constraint: articulated-body algorithm
            return pin.aba(model, data, q, v, tau_s)
        # one pass for M, C q' + G, joint Jacobians and the zero-acceleration drift
        pin.computeAllTerms(model, data, q, v)
        J, gamma = self.system.stabilized_terms(data, v, self.stabilization)
        # KKT in C++: D a - J^T lambda = tau_s - C q' - G, J a = -gamma
        return pin.forwardDynamics(model, data, tau_s, J, gamma)

    def _derivative_python(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """:meth:`derivative` on the Python path (Pinocchio's KKT from Python)."""
        n = self.n
        if self._mixed:
            return self._derivative_mixed(x, u)
        q, v, qm, vm = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        tau_s = self._K * (qm - q)
        a = self._accelerations(q, v, tau_s)
        u = self._motor_torque(x, u)
        am = self._Im_inv * (u - self._Bm * vm - tau_s)
        return np.concatenate((v, a, vm, am))

    def _motor_torque(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``clip(u)`` less the motor friction at each rotor's velocity (n,) [N m].

        The rotor velocity is ``q_m'`` on a flexible joint and ``q_l'`` on a rigid one.
        """
        if self._limited:
            u = applied_torque(u, self.torque_limit)
        if self.robot.has_motor_friction:
            n, nf = self.n, self.n_flexible
            w = x[n : 2 * n].copy()
            w[self._f] = x[2 * n + nf :]
            u = u - self.robot.motor_friction(w)
        return u

    def _derivative_mixed(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """:meth:`derivative` with rigid joints (docs/rigid_joints.md)."""
        n, nf, f = self.n, self.n_flexible, self._f
        v, vm = x[n : 2 * n], x[2 * n + nf :]
        u = self._motor_torque(x, u)
        tau = self._joint_torque(x, u)
        a = self._accelerations(x[:n], v, tau)
        am = self._Im_inv * (u[f] - self._Bm * vm - tau[f])
        return np.concatenate((v, a, vm, am))
