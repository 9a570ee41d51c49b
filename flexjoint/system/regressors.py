"""Regressors linear in the parameters: Slotine-Li ``Y^1`` (13) and the rotor ``Y_t`` (3.2.2).

Pinocchio has no Slotine-Li regressor. With its Christoffel-form Coriolis
matrix, ``C(q, a) b = C(q, b) a``, so by polarization
``C(q, q') w = 1/2 [c(q' + w) - c(q') - c(w)]`` with ``c(v) = C(q, v) v``,
and each ``c`` is ``computeJointTorqueRegressor`` at zero acceleration minus
the static (gravity) regressor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import ControllerError, FlexJointError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.system.constrained_robot import ConstrainedRobot


def slotine_li_regressor(
    robot: FlexibleJointRobot,
    q: np.ndarray,
    dq: np.ndarray,
    w: np.ndarray,
    dw: np.ndarray,
    data: pin.Data | None = None,
) -> np.ndarray:
    """``Y`` (n, 10 n) with ``D(q) w' + C(q, q') w + G(q) = Y P``.

    Parameters
    ----------
    q, dq
        Configuration (n,) [rad] and velocity (n,) [rad/s].
    w, dw
        Reference velocity (n,) [rad/s] and its rate (n,) [rad/s^2].
    data
        Pinocchio data to use (default: the robot's).
    """
    model = robot.model
    data = robot.data if data is None else data
    z = np.zeros(robot.n)

    def R(v: np.ndarray, a: np.ndarray) -> np.ndarray:
        return np.array(pin.computeJointTorqueRegressor(model, data, q, v, a))

    R0 = R(z, z)  # gravity only
    return R(z, dw) + 0.5 * (R(dq + w, z) - R(dq, z) - R(w, z) + R0)


def constrained_regressor(
    system: ConstrainedRobot,
    q: np.ndarray,
    dq: np.ndarray,
    v1: np.ndarray,
    dv1: np.ndarray,
    L: np.ndarray | None = None,
    Ld: np.ndarray | None = None,
) -> np.ndarray:
    """``Y^1`` (n, 10 n) with ``Y^1 P = D L v1' + B v1 + G``, eq. (13) with (25).

    ``B = D L' + C L``, so ``Y^1 = Y_SL(q, q', L v1, L v1' + L' v1)``.
    """
    if L is None or Ld is None:
        L, Ld = system.L_and_Ldot(q, dq)
    return slotine_li_regressor(system.robot, q, dq, L @ v1, L @ dv1 + Ld @ v1)


def torque_regressor(
    d2: np.ndarray, d1: np.ndarray, ddq: np.ndarray, dq: np.ndarray, tau_s: np.ndarray
) -> np.ndarray:
    """``Y_t`` (n, 4 n + 1) = ``[diag(d2), diag(d1), diag(q''), diag(q'), tau_s]``.

    With ``(d2, d1) = (tau_s'', tau_s')`` it satisfies ``Y_t P_t = u`` (16); the
    robust law (28) evaluates it at ``(v_t', v_t)`` (docs/errata.md, erratum 5).
    """
    return np.hstack([np.diag(d2), np.diag(d1), np.diag(ddq), np.diag(dq), tau_s[:, None]])


def torque_regressor_transpose_times(
    d2: np.ndarray,
    d1: np.ndarray,
    ddq: np.ndarray,
    dq: np.ndarray,
    tau_s: np.ndarray,
    r: np.ndarray,
) -> np.ndarray:
    """``Y_t^T r`` (4 n + 1,) without forming ``Y_t``."""
    return np.concatenate([d2 * r, d1 * r, ddq * r, dq * r, [tau_s @ r]])


def torque_parameters(robot: FlexibleJointRobot) -> np.ndarray:
    """``P_t = [I_ts, B_ts, I_m, B_m, 1]`` (4 n_f + 1,) of the flexible joints' drives.

    A rigid joint has no torque stage (docs/rigid_joints.md), so no entry here.
    """
    f = robot.flexible_index
    return np.concatenate(
        [
            robot.torque_inertia,
            robot.torque_damping,
            robot.rotor_inertia[f],
            robot.rotor_damping[f],
            [1.0],
        ]
    )


@dataclass(frozen=True)
class BaseParameters:
    """A reduction of ``P`` (10 n,) to identifiable base parameters ``P_b = P[idx] + beta P[rest]``.

    Attributes
    ----------
    independent
        Indices of the columns of ``Y`` kept (r_b,).
    dependent
        The other columns.
    beta
        (r_b, 10 n - r_b) with ``Y[:, dependent] = Y[:, independent] beta``.
    """

    independent: np.ndarray
    dependent: np.ndarray
    beta: np.ndarray

    @property
    def size(self) -> int:
        """Number of base parameters."""
        return int(self.independent.size)

    def reduce(self, P: np.ndarray) -> np.ndarray:
        """``P_b`` (r_b,) from the full ``P``."""
        return P[self.independent] + self.beta @ P[self.dependent]

    def expand(self, P_b: np.ndarray, P_rest: np.ndarray) -> np.ndarray:
        """A full ``P`` with ``reduce(P) == P_b`` and the dependent entries ``P_rest``."""
        P = np.empty(self.independent.size + self.dependent.size)
        P[self.dependent] = P_rest
        P[self.independent] = P_b - self.beta @ P_rest
        return P


def base_parameters(
    system: ConstrainedRobot,
    q_ref: np.ndarray,
    samples: int = 40,
    seed: int = 0,
    rtol: float = 1e-9,
    spread: float = 0.3,
) -> BaseParameters:
    """Identifiable parameter combinations of ``Y^1`` on the constraint (pivoted QR).

    The regressor is stacked at ``samples`` random states on the constraint
    (``q^1`` within ``spread`` [rad] of ``q_ref``'s, random velocities);
    columns whose pivoted-QR diagonal falls below ``rtol`` times the largest
    are expressed through the others.
    """
    import scipy.linalg

    rng = np.random.default_rng(seed)
    rows = []
    n1 = system.n_free
    q = np.asarray(q_ref, dtype=float)
    for _ in range(samples):
        q1 = q[system.independent] + rng.uniform(-spread, spread, n1)
        try:
            qs = system.full(q1, system.sigma(q1, q[system.dependent]))
        except FlexJointError as exc:
            raise ControllerError(
                f"cannot sample the constraint for base parameters: {exc}"
            ) from exc
        L = system.L(qs)
        dq = L @ rng.normal(size=n1)
        rows.append(constrained_regressor(system, qs, dq, rng.normal(size=n1), rng.normal(size=n1)))
    W = np.vstack(rows)
    _, R, piv = scipy.linalg.qr(W, mode="economic", pivoting=True)
    d = np.abs(np.diag(R))
    rank = int(np.sum(d > rtol * d[0]))
    idx, rest = piv[:rank], piv[rank:]
    beta = np.linalg.lstsq(W[:, idx], W[:, rest], rcond=None)[0]
    order = np.argsort(idx)
    return BaseParameters(idx[order], np.sort(rest), beta[order][:, np.argsort(rest)])


__all__ = [
    "BaseParameters",
    "base_parameters",
    "constrained_regressor",
    "slotine_li_regressor",
    "torque_parameters",
    "torque_regressor",
    "torque_regressor_transpose_times",
]
