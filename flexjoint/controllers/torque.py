"""Torque stages: make the spring torque ``tau_s`` follow ``tau_sd``.

* :class:`JointTorqueStage` -- eq. (20), drive parameters from its own model.
* :class:`RobustTorqueStage` -- eq. (28) with the single-bound law (30) or
  the per-parameter law (40) of Remark 3.

With ``e_t = tau_s - tau_sd``, ``v_t = tau_sd' - Lambda_t e_t``, ``r_t = tau_s' - v_t``:
``u = I_ts v_t' + B_ts v_t + h_ts - K_tD r_t`` with
``h_ts = I_m q_l'' + B_m q_l' + tau_s`` and ``q_l''`` the model estimate (Remark 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flexjoint.controllers.gains import TorqueGains, diagonal
from flexjoint.controllers.stages import NativeSpec, TorqueStage
from flexjoint.exceptions import ControllerError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.plant.measurement import Measurement
from flexjoint.system.regressors import torque_parameters, torque_regressor_transpose_times

LAWS: tuple[str, ...] = ("per-parameter", "single")
#: The versions of the default robust bounds (docs/scenario.md, parameter uncertainty).
BOUNDS: tuple[str, ...] = ("amended", "v1")


def default_rho(P_t: np.ndarray, law: str, version: str = "amended") -> np.ndarray:
    """The default bounds of law (40) (4 n_f + 1,) or (30) (1,) from the model's ``P_t``.

    ``"amended"`` (the amendment of 2026-12-16, docs/scenario.md): ``rho_i = 0.5
    |P_t_hat_i|`` with ``rho = 0`` on the last component, the constant 1 that
    multiplies ``tau_s`` in ``h_ts`` (known exactly); law (30): ``rho = 0.5
    ||P_t_hat[:-1]||``, the constant left out. ``"v1"`` (the first version):
    ``0.5 |P_t_hat|`` on every component and ``0.5 ||P_t_hat||``.

    Raises
    ------
    ControllerError
        An unknown ``law`` or ``version``.
    """
    if law not in LAWS:
        raise ControllerError(f"unknown robust law {law!r}; use one of {LAWS}")
    if version not in BOUNDS:
        raise ControllerError(f"unknown robust bounds {version!r}; use one of {BOUNDS}")
    P = np.asarray(P_t, dtype=float)
    uncertain = P if version == "v1" else P[:-1]
    if law == "single":
        return np.array([0.5 * float(np.linalg.norm(uncertain))])
    rho = 0.5 * np.abs(P)
    if version == "amended":
        rho[-1] = 0.0
    return rho


@dataclass(frozen=True)
class TorqueSignals:
    """The torque-loop reference signals at one tick (n,) each.

    Attributes
    ----------
    v_t, dv_t
        ``v_t`` [N m/s] and ``v_t'`` [N m/s^2].
    r_t
        ``tau_s' - v_t`` [N m/s].
    """

    v_t: np.ndarray
    dv_t: np.ndarray
    r_t: np.ndarray


class JointTorqueStage(TorqueStage):
    """The joint torque controller (20).

    Parameters
    ----------
    robot
        The controller's model of the robot (only its drives are used).
    gains
        :class:`TorqueGains` (K_tD, Lambda_t).
    """

    def __init__(self, robot: FlexibleJointRobot, gains: TorqueGains) -> None:
        super().__init__(robot, gains)
        self.P_t = torque_parameters(robot)

    def signals(
        self, m: Measurement, tau_sd: np.ndarray, d1: np.ndarray, d2: np.ndarray
    ) -> TorqueSignals:
        """``v_t``, ``v_t'``, ``r_t`` from the measurement and ``tau_sd, tau_sd', tau_sd''``.

        ``e_t = tau_s - tau_sd``, ``v_t = tau_sd' - Lambda_t e_t``, ``r_t = tau_s' - v_t``
        (the signals of (20) and (28)).
        """
        lam_t = self.gains.Lambda_t
        v_t = d1 - lam_t * (m.tau_s - tau_sd)
        dv_t = d2 - lam_t * (m.dtau_s - d1)
        return TorqueSignals(v_t, dv_t, m.dtau_s - v_t)

    def control(
        self,
        m: Measurement,
        tau_sd: np.ndarray,
        d1: np.ndarray,
        d2: np.ndarray,
        ddq: np.ndarray,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Input torque u (n_f,) [N m] of (20) and values to log (none)."""
        s = self.signals(m, tau_sd, d1, d2)
        return self._law(self.P_t, s, self.flexible(ddq), m), {}

    def flexible(self, v: np.ndarray) -> np.ndarray:
        """The flexible joints' entries (n_f,) of a joint vector (n,)."""
        return v if self.robot.n_flexible == self.robot.n else v[self.robot.flexible_index]

    def _law(self, P: np.ndarray, s: TorqueSignals, ddq: np.ndarray, m: Measurement) -> np.ndarray:
        """``Y_t(v_t', v_t, q'', q', tau_s) P - K_tD r_t`` without forming ``Y_t``, (20)/(28).

        ``ddq`` is (n_f,) (the flexible joints'); so are the result and ``P``'s blocks.
        """
        n = self.robot.n_flexible
        return (
            P[:n] * s.dv_t
            + P[n : 2 * n] * s.v_t
            + P[2 * n : 3 * n] * ddq
            + P[3 * n : 4 * n] * self.flexible(m.dq)
            + P[4 * n] * m.tau_s
            - self.gains.K_tD * s.r_t
        )

    def _arrays(self) -> dict[str, Any]:
        g = self.gains
        return {"P_t": self.P_t, "K_tD": g.K_tD, "Lambda_t": g.Lambda_t}

    def native_spec(self) -> NativeSpec | None:
        """Torque law ``PLAIN`` (control.hpp, eq. (20)) for this exact class, else None."""
        if type(self) is not JointTorqueStage:
            return None
        return NativeSpec("PLAIN", self._arrays())


class RobustTorqueStage(JointTorqueStage):
    """The robust joint torque controller (28) with law (40) or (30).

    ``u = Y_t(v_t', v_t) P_t_hat - K_tD r_t + Y_t Delta_u``.

    Parameters
    ----------
    law
        ``"per-parameter"`` (40): bounds ``rho_i`` and layers ``epsilon_i`` per
        component of ``P_t``; ``"single"`` (30): one bound ``rho`` and one ``epsilon``.
    rho
        Bounds: (4 n_f + 1,) or scalar for ``"per-parameter"``; a scalar for ``"single"``
        (n_f flexible joints: the stage has no bound on a rigid joint).
        Default :func:`default_rho` (the amended bounds: ``0.5 |P_t_hat_i|`` with 0 on
        the constant last component, or ``0.5 ||P_t_hat[:-1]||``; docs/scenario.md,
        parameter uncertainty).
    epsilon
        Boundary layer(s), same shapes as ``rho``; default 0.3.
    """

    def __init__(
        self,
        robot: FlexibleJointRobot,
        gains: TorqueGains,
        law: str = "per-parameter",
        rho: Any = None,
        epsilon: Any = 0.3,
    ) -> None:
        super().__init__(robot, gains)
        if law not in LAWS:
            raise ControllerError(f"unknown robust law {law!r}; use one of {LAWS}")
        self.law = law
        p = self.P_t.size
        rho_v = default_rho(self.P_t, law) if rho is None else rho
        if law == "single":
            self.rho = diagonal(rho_v, 1, "rho", allow_zero=True)
            self.epsilon = diagonal(epsilon, 1, "epsilon")
        else:
            self.rho = diagonal(rho_v, p, "rho", allow_zero=True)
            self.epsilon = diagonal(epsilon, p, "epsilon")

    def delta_u(self, w: np.ndarray) -> np.ndarray:
        """``Delta_u`` (4 n_f + 1,) from ``w = Y_t^T r_t``, law (30) or (40)."""
        if self.law == "single":
            norm = float(np.linalg.norm(w))
            rho, eps = float(self.rho[0]), float(self.epsilon[0])
            return -rho * w / norm if norm > eps else -(rho / eps) * w
        a = np.abs(w)
        return np.where(a > self.epsilon, -self.rho * np.sign(w), -(self.rho / self.epsilon) * w)

    def control(  # noqa: D102
        self,
        m: Measurement,
        tau_sd: np.ndarray,
        d1: np.ndarray,
        d2: np.ndarray,
        ddq: np.ndarray,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        s = self.signals(m, tau_sd, d1, d2)
        ddq, dq = self.flexible(ddq), self.flexible(m.dq)
        w = torque_regressor_transpose_times(s.dv_t, s.v_t, ddq, dq, m.tau_s, s.r_t)
        du = self.delta_u(w)
        u = self._law(self.P_t + du, s, ddq, m)  # Y_t (P_hat + Delta_u) - K_tD r_t
        return u, {"delta_u": du}

    def native_spec(self) -> NativeSpec | None:
        """Torque law ``PER_PARAMETER`` (40) or ``SINGLE`` (30) of (28) (control.hpp), else None."""
        if type(self) is not RobustTorqueStage:
            return None
        arrays = self._arrays()
        arrays.update(rho=self.rho, epsilon=self.epsilon)
        return NativeSpec("SINGLE" if self.law == "single" else "PER_PARAMETER", arrays)


__all__ = [
    "BOUNDS",
    "LAWS",
    "JointTorqueStage",
    "RobustTorqueStage",
    "TorqueSignals",
    "default_rho",
]
