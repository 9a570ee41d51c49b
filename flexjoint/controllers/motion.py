"""Motion stages: measured link state in, desired joint torque ``tau_sd`` out.

* :class:`ConstrainedMotionController` -- eq. (17), parameters known (its own model).
* :class:`AdaptiveMotionController` -- eq. (25) with the update law (31).
* :class:`RigidMotionController` -- (17) on the rigid model ``D + I_m``, ``C + B_m``
  (the paper's baseline of Figs. 7-8).

All share ``v^1 = q_d^1' - Lambda_l (q^1 - q_d^1)``, ``r_l = q^1' - v^1``,
``F_c = J_c^T lambda_d - J_c^T k_I z`` with ``z = int (lambda - lambda_d) dt``, and

``tau_sd = [D L v^1' + B v^1 + G] - K_lD L r_l - F_c``,

where the bracket (the *feedforward*) is what the variants change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import ControllerError
from ..reduced import ConstrainedRobot
from ..regressors import BaseParameters, base_parameters, slotine_li_regressor
from ..robot import FlexibleJointRobot
from .gains import MotionGains, diagonal
from .reference import ConstrainedReference


@dataclass(frozen=True, slots=True)
class MotionTerms:
    """Intermediate quantities of one evaluation of a motion stage.

    Attributes
    ----------
    tau_sd
        Desired joint torque (n,) [N m].
    L, Ld
        ``L``, ``L'`` (n, n - kappa).
    J
        ``J_c`` (kappa, n).
    r
        ``r_l`` (n - kappa,) [rad/s].
    lam_d
        Desired multipliers (kappa,).
    Y
        The regressor used (adaptive only), else None.
    D, b
        The model's ``D(q)`` (n, n) and ``C(q, q') q' + G(q)`` (n,) when the
        stage computed them (reused by :meth:`link_acceleration`), else None.
    """

    tau_sd: np.ndarray
    L: np.ndarray
    Ld: np.ndarray
    J: np.ndarray
    r: np.ndarray
    lam_d: np.ndarray
    Y: np.ndarray | None = None
    D: np.ndarray | None = None
    b: np.ndarray | None = None


class ConstrainedMotionController:
    """The constrained motion controller (17) on the controller's own model.

    Parameters
    ----------
    model
        The controller's model of the robot and constraint (never the plant's object).
    reference
        ``q_d^1(t)``, ``lambda_d(t)``.
    gains
        :class:`MotionGains` (K_lD, Lambda_l, k_I).
    """

    def __init__(
        self, model: ConstrainedRobot, reference: ConstrainedReference, gains: MotionGains
    ) -> None:
        n, k = model.n, model.kappa
        if gains.K_lD.shape != (n,) or gains.Lambda_l.shape != (n - k,) or gains.k_I.shape != (k,):
            raise ControllerError(
                f"gains are for another arm: K_lD {gains.K_lD.shape}, Lambda_l "
                f"{gains.Lambda_l.shape}, k_I {gains.k_I.shape}; this one needs ({n},), "
                f"({n - k},), ({k},): build them with MotionGains.make({n}, {k}, ...)"
            )
        if reference.system.n != n or reference.system.kappa != k:
            raise ControllerError("reference was built for another constrained robot")
        self.model = model
        self.robot = model.robot
        self.reference = reference
        self.gains = gains
        self._data = self.robot.model.createData()
        self.z = np.zeros(k)

    def reset(self) -> None:
        """Zero the force integral and restart the reference."""
        self.z = np.zeros(self.model.kappa)
        self.reference.reset()

    @property
    def parameters(self) -> np.ndarray | None:
        """Current parameter estimate (adaptive stages), else None."""
        return None

    # -------------------------------------------------------------- the law
    def feedforward(
        self, q: np.ndarray, dq: np.ndarray, w: np.ndarray, dw: np.ndarray, params: Any = None
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        """``D w' + C(q, q') w + G`` (n,) [N m] with ``w = L v^1``, ``w' = L v^1' + L' v^1``.

        Returns ``(feedforward, Y, D, b)``: the regressor if one was used, and
        ``D``, ``b = C q' + G`` if they were computed (else None).
        """
        model, data = self.robot.model, self._data
        D = pin.crba(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, dq)
        G = pin.computeGeneralizedGravity(model, data, q)
        return D @ dw + C @ w + G, None, D, C @ dq + G

    def desired_torque(
        self, t: float, q: np.ndarray, dq: np.ndarray, z: np.ndarray, params: Any = None
    ) -> MotionTerms:
        """Evaluate (17)/(25) at time t, state (q, q'), force integral z (kappa,)."""
        system, g = self.model, self.gains
        ind = system.independent
        ref = self.reference.motion(t)
        lam_d = self.reference.force(t)
        J, _, L, Ld = system.reduced_kinematics(q, dq)
        q1, dq1 = q[ind], dq[ind]
        e1 = q1 - ref[0]
        v1 = ref[1] - g.Lambda_l * e1
        dv1 = ref[2] - g.Lambda_l * (dq1 - ref[1])
        r = dq1 - v1
        ff, Y, D, b = self.feedforward(q, dq, L @ v1, L @ dv1 + Ld @ v1, params)
        F_c = J.T @ (lam_d - g.k_I * z)
        tau_sd = ff - g.K_lD * (L @ r) - F_c
        return MotionTerms(tau_sd, L, Ld, J, r, lam_d, Y, D, b)

    def link_acceleration(
        self, q: np.ndarray, dq: np.ndarray, tau_s: np.ndarray, terms: MotionTerms | None = None
    ) -> np.ndarray:
        """Model estimate of ``q_l''`` (n,) [rad/s^2] from (15) (Remark 2).

        ``terms`` from :meth:`desired_torque` at the same ``(q, q')`` lets it
        reuse ``L``, ``L'``, ``D`` and ``C q' + G``.
        """
        system = self.model
        model, data = self.robot.model, self._data
        dq1 = dq[system.independent]
        if system.kappa == 0:
            return np.array(pin.aba(model, data, q, dq, tau_s))
        if terms is not None:
            # The KKT solution with J q'' = J L' q1' is (15)'s (J L = 0): one C++ call.
            gamma = -(terms.J @ (terms.Ld @ dq1))
            return np.array(pin.forwardDynamics(model, data, q, dq, tau_s, terms.J, gamma))
        L, Ld = system.L_and_Ldot(q, dq)
        D = pin.crba(model, data, q)
        b = pin.nonLinearEffects(model, data, q, dq)
        rhs = L.T @ (tau_s - D @ (Ld @ dq1) - b)
        ddq1 = np.linalg.solve(L.T @ D @ L, rhs)
        return L @ ddq1 + Ld @ dq1

    def parameter_rate(self, t: float, terms: MotionTerms) -> np.ndarray | None:
        """Rate of the parameter estimate (adaptive stages), else None."""
        return None

    def advance(
        self,
        period: float,
        lam: np.ndarray,
        terms: MotionTerms,
        rate: np.ndarray | None = None,
    ) -> None:
        """Integrate the controller state over one period (rectangle rule).

        ``rate`` is :meth:`parameter_rate` for these terms if already computed.
        """
        self.z = self.z + period * (lam - terms.lam_d)


class RigidMotionController(ConstrainedMotionController):
    """(17) on the rigid model ``D_bar = D + I_m``, ``C_bar = C + B_m`` (Section 4 baseline)."""

    def feedforward(  # noqa: D102
        self, q: np.ndarray, dq: np.ndarray, w: np.ndarray, dw: np.ndarray, params: Any = None
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        ff, _, D, b = super().feedforward(q, dq, w, dw)
        r = self.robot
        return ff + r.rotor_inertia * dw + r.rotor_damping * w, None, D, b


class AdaptiveMotionController(ConstrainedMotionController):
    """The adaptive constrained motion controller (25) with update law (31).

    ``tau_sd = Y^1(q^1, q^1', v^1, v^1') P_hat - K_lD L r_l - F_c`` and
    ``P_hat' = -Gamma^-1 Y^1^T L r_l``. The estimate starts from the model's
    inertial parameters. The model's Pinocchio inertias follow the estimate
    (they give the ``q_l''`` estimate of Remark 2).

    The native backend (:mod:`~flexjoint.controllers.native_step`) updates its
    own copy of the model and leaves the Pinocchio inertias here behind: they
    are brought up to the estimate when :attr:`robot` is next read. Every read
    in flexjoint goes through :attr:`robot`; ``model.robot`` is the same object
    but does not sync, so read the model through :attr:`robot`.

    Parameters
    ----------
    adaptation_gain
        ``Gamma^-1`` as a scalar or (r,) diagonal [parameter units^2 / (N m rad)].
    base
        Adapt the identifiable base parameters only (see
        :func:`~flexjoint.regressors.base_parameters`); needs ``q_ref``.
    q_ref
        A configuration on the constraint, around which the base parameters are found.
    """

    def __init__(
        self,
        model: ConstrainedRobot,
        reference: ConstrainedReference,
        gains: MotionGains,
        adaptation_gain: Any = 1.0,
        *,
        base: bool = False,
        q_ref: np.ndarray | None = None,
    ) -> None:
        # Own a private copy: the estimate rewrites its Pinocchio inertias.
        own = model.robot.with_inertial_parameters(model.robot.inertial_parameters())
        model = ConstrainedRobot(
            own,
            model.constraints,
            independent=model.independent.tolist(),
            singular_tol=model.singular_tol,
            backend=model.backend,
        )
        super().__init__(model, reference, gains)
        self._P0 = self.robot.inertial_parameters()
        self.basis: BaseParameters | None = None
        if base:
            if q_ref is None:
                raise ControllerError("base=True needs q_ref, a configuration on the constraint")
            self.basis = base_parameters(model, q_ref)
            size = self.basis.size
        else:
            size = self._P0.size
        self.gamma_inv = diagonal(
            adaptation_gain, size, "adaptation_gain (Gamma^-1)", allow_zero=True
        )
        self.P_hat = self._initial()

    #: A P_hat whose inertias the Pinocchio model still has to take (set by native steps).
    _stale_P: np.ndarray | None = None

    @property
    def robot(self) -> FlexibleJointRobot:
        """The private model, its Pinocchio inertias synced to the latest estimate."""
        if self._stale_P is not None:
            P, self._stale_P = self._stale_P, None
            self._sync_model(P)
        return self._robot

    @robot.setter
    def robot(self, robot: FlexibleJointRobot) -> None:
        self._robot = robot

    def _initial(self) -> np.ndarray:
        return self._P0.copy() if self.basis is None else self.basis.reduce(self._P0)

    def reset(self) -> None:  # noqa: D102
        super().reset()
        self._stale_P = None
        self.P_hat = self._initial()
        self._sync_model(self.P_hat)

    @property
    def parameters(self) -> np.ndarray:
        """Current estimate ``P_hat`` (full 10 n, or base parameters)."""
        return self.P_hat

    def full_parameters(self, P_hat: np.ndarray) -> np.ndarray:
        """The full 10 n-vector that the estimate stands for."""
        if self.basis is None:
            return P_hat
        return self.basis.expand(P_hat, self._P0[self.basis.dependent])

    def _sync_model(self, P_hat: np.ndarray) -> None:
        P = self.full_parameters(P_hat)
        model = self.robot.model
        for j in range(1, model.njoints):
            model.inertias[j] = pin.Inertia.FromDynamicParameters(P[10 * (j - 1) : 10 * j])

    def feedforward(  # noqa: D102
        self, q: np.ndarray, dq: np.ndarray, w: np.ndarray, dw: np.ndarray, params: Any = None
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        P = self.P_hat if params is None else params
        Y = slotine_li_regressor(self.robot, q, dq, w, dw, self._data)
        if self.basis is not None:
            Y = Y[:, self.basis.independent]
        return Y @ P, Y, None, None

    def parameter_rate(self, t: float, terms: MotionTerms) -> np.ndarray:
        """``P_hat' = -Gamma^-1 Y^T L r_l``, eq. (31)."""
        assert terms.Y is not None
        return -self.gamma_inv * (terms.Y.T @ (terms.L @ terms.r))

    def advance(  # noqa: D102
        self,
        period: float,
        lam: np.ndarray,
        terms: MotionTerms,
        rate: np.ndarray | None = None,
    ) -> None:
        super().advance(period, lam, terms)
        if rate is None:
            rate = self.parameter_rate(0.0, terms)
        self.P_hat = self.P_hat + period * rate
        self._sync_model(self.P_hat)


__all__ = [
    "AdaptiveMotionController",
    "ConstrainedMotionController",
    "MotionTerms",
    "RigidMotionController",
]
