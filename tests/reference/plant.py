"""The plant's KKT system solved in numpy, term by term (a check for ``Plant.derivative``).

``D a - J_c^T lambda = tau_s - C q' - G`` and
``J_c a = -(J_c' q' + 2 w Psi' + w^2 Psi)`` (Baumgarte rate ``w``), eliminated
through the Schur complement ``S = J_c D^-1 J_c^T``; the rotors follow
``I_m q_m'' = u - B_m q_m' - tau_s`` with ``tau_s = K_s (q_m - q_l)``.

With friction and limits (docs/friction.md), written out here from the model's
``damping``/``friction`` and the drives' fields: the link side has ``tau_s - d q' -
f_c tanh(q'/w_l)``, the rotor ``clip(u) - B_m q_m' - (F_c + (F_s - F_c) exp(-(q_m'/v_s)^2))
tanh(q_m'/w) - tau_s``.
"""

from __future__ import annotations

import weakref

import numpy as np
import pinocchio as pin
import scipy.linalg

import flexjoint as fj

_data: weakref.WeakKeyDictionary[fj.Plant, pin.Data] = weakref.WeakKeyDictionary()


def link_dynamics_reference(
    plant: fj.Plant, q: np.ndarray, v: np.ndarray, tau_s: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Link accelerations (n,) [rad/s^2] and lambda (kappa,) of ``plant`` at ``(q, v)``."""
    model = plant.robot.model
    if plant not in _data:
        _data[plant] = model.createData()
    data = _data[plant]
    w_l = plant.robot.link_friction_width
    tau_s = tau_s - np.asarray(model.damping) * v - np.asarray(model.friction) * np.tanh(v / w_l)
    D = pin.crba(model, data, q)  # upper triangle, which cho_factor reads
    b = pin.nonLinearEffects(model, data, q, v)
    kin = plant.system.kinematics(q, v)
    J, Jdot = kin.J, kin.Jdot
    assert Jdot is not None
    w = plant.stabilization
    gamma = Jdot @ v + 2.0 * w * (J @ v) + w * w * kin.psi
    cho = scipy.linalg.cho_factor(D)
    Dinv_rhs = scipy.linalg.cho_solve(cho, np.column_stack([tau_s - b, J.T]))
    a0, DinvJt = Dinv_rhs[:, 0], Dinv_rhs[:, 1:]
    S = J @ DinvJt
    lam = np.linalg.solve(S, -gamma - J @ a0) if plant.kappa else np.zeros(0)
    return a0 + DinvJt @ lam, lam


def derivative_reference(plant: fj.Plant, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The state derivative (4 n,) of ``plant`` at ``x`` (4 n,) with input ``u`` (n,) [N m]."""
    n = plant.n
    q, v, qm, vm = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
    robot = plant.robot
    tau_s = robot.stiffness * (qm - q)
    a, _ = link_dynamics_reference(plant, q, v, tau_s)
    drives = [robot.drives[name] for name in robot.joint_names]
    limit = np.array([np.inf if d.torque_limit is None else d.torque_limit for d in drives])
    u = np.minimum(np.maximum(u, -limit), limit)
    fm = np.array(
        [
            (f.coulomb + (f.static - f.coulomb) * np.exp(-((s / f.stribeck_velocity) ** 2)))
            * np.tanh(s / f.width)
            for f, s in zip((d.friction for d in drives), vm, strict=True)
        ]
    )
    am = (u - robot.rotor_damping * vm - fm - tau_s) / robot.rotor_inertia
    return np.concatenate([v, a, vm, am])


__all__ = ["derivative_reference", "link_dynamics_reference"]
