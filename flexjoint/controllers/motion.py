"""The built-in motion stages: measured link state in, desired joint torque ``tau_sd`` out.

* :class:`ConstrainedMotionStage` -- eq. (17), parameters known (its own model).
* :class:`AdaptiveMotionStage` -- eq. (25) with the update law (31).
* :class:`RigidMotionStage` -- (17) on the rigid model ``D + I_m``, ``C + B_m``
  (the paper's baseline of Figs. 7-8).

All share ``v^1 = q_d^1' - Lambda_l (q^1 - q_d^1)``, ``r_l = q^1' - v^1``,
``F_c = J_c^T lambda_d - J_c^T k_I z`` with ``z = int (lambda - lambda_d) dt``, and

``tau_sd = [D L v^1' + B v^1 + G] - K_lD L r_l - F_c (+ tau_fl(q'))``,

where ``tau_fl`` is the model's link friction from the URDF (docs/friction.md;
zero without one) and the bracket (the *feedforward*) is what the variants change.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.controllers.gains import MotionGains, diagonal
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.stages import MotionStage, MotionTerms, NativeSpec
from flexjoint.exceptions import ControllerError
from flexjoint.native.losses import link_friction_arrays
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.system.regressors import BaseParameters, base_parameters, slotine_li_regressor


class ConstrainedMotionStage(MotionStage):
    """The constrained motion controller (17) on the controller's own model.

    Parameters
    ----------
    system
        The controller's model of the robot and constraint (never the plant's object).
    reference
        ``q_d^1(t)``, ``lambda_d(t)``.
    gains
        :class:`MotionGains` (K_lD, Lambda_l, k_I).
    """

    def __init__(
        self, system: ConstrainedRobot, reference: ConstrainedReference, gains: MotionGains
    ) -> None:
        super().__init__(system, reference, gains)
        self._data = self.robot.model.createData()

    # -------------------------------------------------------------- the law
    def feedforward(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        w: np.ndarray,
        dw: np.ndarray,
        P_hat: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        """``D w' + C(q, q') w + G`` (n,) [N m] with ``w = L v^1``, ``w' = L v^1' + L' v^1``.

        The bracket of (17) (``D L v^1' + B v^1 + G`` with ``B = D L' + C L``, (12)).
        Returns ``(feedforward, Y, D, b)``: the regressor if one was used, and
        ``D``, ``b = C q' + G`` if they were computed (else None).
        """
        model, data = self.robot.model, self._data
        D = pin.crba(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, dq)
        G = pin.computeGeneralizedGravity(model, data, q)
        return D @ dw + C @ w + G, None, D, C @ dq + G

    def desired_torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        z: np.ndarray,
        P_hat: np.ndarray | None = None,
    ) -> MotionTerms:
        """Evaluate (17) (or (25)) at time t [s], state (q, q'), force integral z (kappa,)."""
        system, g = self.system, self.gains
        ind = system.independent
        ref = self.reference.motion(t)
        lam_d = self.reference.force(t)
        J, _, L, Ld = system.reduced_kinematics(q, dq)
        q1, dq1 = q[ind], dq[ind]
        e1 = q1 - ref[0]
        v1 = ref[1] - g.Lambda_l * e1
        dv1 = ref[2] - g.Lambda_l * (dq1 - ref[1])
        r = dq1 - v1
        ff, Y, D, b = self.feedforward(q, dq, L @ v1, L @ dv1 + Ld @ v1, P_hat)
        F_c = J.T @ (lam_d - g.k_I * z)
        tau_sd = ff - g.K_lD * (L @ r) - F_c
        if self.robot.has_link_friction:  # the model's URDF friction, from the measured q'
            tau_sd = tau_sd + self.robot.link_friction(dq)
        return MotionTerms(tau_sd, L, Ld, J, r, lam_d, Y, D, b)

    def link_acceleration(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        tau_s: np.ndarray,
        P_hat: np.ndarray | None = None,
        terms: MotionTerms | None = None,
    ) -> np.ndarray:
        """Model estimate of ``q_l''`` (n,) [rad/s^2] from (15) (Remark 2).

        ``terms`` from :meth:`desired_torque` at the same ``(q, q')`` lets it
        reuse ``L``, ``L'``, ``D`` and ``C q' + G``.
        """
        system = self.system
        model, data = self.robot.model, self._data
        dq1 = dq[system.independent]
        if self.robot.has_link_friction:  # the model's link equation has tau_s - tau_fl(q')
            tau_s = tau_s - self.robot.link_friction(dq)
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

    def _gain_arrays(self) -> dict[str, Any]:
        g = self.gains
        return {
            "K_lD": g.K_lD,
            "Lambda_l": g.Lambda_l,
            "k_I": g.k_I,
            **link_friction_arrays(self.robot),
        }

    def native_spec(self) -> NativeSpec | None:
        """Kernel ``KNOWN`` (control.hpp, eq. (17)) for this exact class, else None."""
        if type(self) is not ConstrainedMotionStage:
            return None
        return NativeSpec("KNOWN", self._gain_arrays())


class RigidMotionStage(ConstrainedMotionStage):
    """(17) on the rigid model ``D_bar = D + I_m``, ``C_bar = C + B_m`` (Section 4 baseline)."""

    def feedforward(  # noqa: D102
        self,
        q: np.ndarray,
        dq: np.ndarray,
        w: np.ndarray,
        dw: np.ndarray,
        P_hat: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        ff, _, D, b = super().feedforward(q, dq, w, dw)
        return ff + self._I_m * dw + self.robot.rotor_damping * w, None, D, b

    @property
    def _I_m(self) -> np.ndarray:
        """I_m (n,) of the flexible joints, 0 on rigid ones (their rotor is in D already)."""
        r = self.robot
        return r.rotor_inertia if not r.has_rigid else np.where(r.flexible, r.rotor_inertia, 0.0)

    def native_spec(self) -> NativeSpec | None:
        """Kernel ``RIGID`` (control.hpp, eq. (17) on ``D + I_m``, ``C + B_m``), else None."""
        if type(self) is not RigidMotionStage:
            return None
        arrays = self._gain_arrays()
        arrays.update(I_m=self._I_m, B_m=self.robot.rotor_damping)
        return NativeSpec("RIGID", arrays)


class AdaptiveMotionStage(ConstrainedMotionStage):
    """The adaptive constrained motion controller (25) with update law (31).

    ``tau_sd = Y^1(q^1, q^1', v^1, v^1') P_hat - K_lD L r_l - F_c`` and
    ``P_hat' = -Gamma^-1 Y^1^T L r_l``. The estimate starts from the model's
    inertial parameters (:meth:`initial_parameters`) and lives in the controller
    state. The stage's private robot takes the inertias of the ``P_hat`` it is
    given (a cache, refreshed when ``P_hat`` differs): they give the ``q_l''``
    estimate of Remark 2.

    Parameters
    ----------
    adaptation_gain
        ``Gamma^-1`` as a scalar or (r,) diagonal [parameter units^2 / (N m rad)].
    base
        Adapt the identifiable base parameters only (see
        :func:`~flexjoint.system.regressors.base_parameters`); needs ``q_ref``.
    q_ref
        A configuration on the constraint, around which the base parameters are found.
    """

    def __init__(
        self,
        system: ConstrainedRobot,
        reference: ConstrainedReference,
        gains: MotionGains,
        adaptation_gain: Any = 1.0,
        *,
        base: bool = False,
        q_ref: np.ndarray | None = None,
    ) -> None:
        # Own a private copy: the estimate rewrites its Pinocchio inertias.
        own = system.robot.with_inertial_parameters(system.robot.inertial_parameters())
        system = ConstrainedRobot(
            own,
            system.constraints,
            independent=system.independent.tolist(),
            singular_tol=system.singular_tol,
            backend=system.backend,
        )
        super().__init__(system, reference, gains)
        self._P0 = self.robot.inertial_parameters()
        self.basis: BaseParameters | None = None
        if base:
            if q_ref is None:
                raise ControllerError("base=True needs q_ref, a configuration on the constraint")
            self.basis = base_parameters(system, q_ref)
            size = self.basis.size
        else:
            size = self._P0.size
        self.gamma_inv = diagonal(
            adaptation_gain, size, "adaptation_gain (Gamma^-1)", allow_zero=True
        )
        self._synced: np.ndarray | None = None  # the P_hat the private inertias stand for

    def initial_parameters(self) -> np.ndarray:
        """``P_hat`` at the start: the model's parameters (full 10 n, or base r)."""
        return self._P0.copy() if self.basis is None else self.basis.reduce(self._P0)

    def full_parameters(self, P_hat: np.ndarray) -> np.ndarray:
        """The full 10 n-vector that the estimate stands for."""
        if self.basis is None:
            return P_hat
        return self.basis.expand(P_hat, self._P0[self.basis.dependent])

    def _estimate(self, P_hat: np.ndarray | None) -> np.ndarray:
        if P_hat is None:
            raise ControllerError(
                "the adaptive motion stage needs the estimate P_hat (the controller's "
                "state.P_hat, or initial_parameters() at the start)"
            )
        return P_hat

    def sync_model(self, P_hat: np.ndarray) -> None:
        """Give the private Pinocchio model the inertias of ``P_hat`` (if it has others)."""
        last = self._synced
        if last is P_hat or (last is not None and np.array_equal(last, P_hat)):
            return
        P = self.full_parameters(P_hat)
        model = self.robot.model
        for j in range(1, model.njoints):
            model.inertias[j] = pin.Inertia.FromDynamicParameters(P[10 * (j - 1) : 10 * j])
        self._synced = P_hat if not P_hat.flags.writeable else P_hat.copy()

    def feedforward(  # noqa: D102
        self,
        q: np.ndarray,
        dq: np.ndarray,
        w: np.ndarray,
        dw: np.ndarray,
        P_hat: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        P = self._estimate(P_hat)
        # the regressor of (25) does not depend on the inertias: no sync needed
        Y = slotine_li_regressor(self.robot, q, dq, w, dw, self._data)
        if self.basis is not None:
            Y = Y[:, self.basis.independent]
        if self.robot.has_rigid:  # the rigid rotors' inertia (armature) is known, not adapted
            return Y @ P + np.asarray(self.robot.model.armature) * dw, Y, None, None
        return Y @ P, Y, None, None

    def link_acceleration(  # noqa: D102
        self,
        q: np.ndarray,
        dq: np.ndarray,
        tau_s: np.ndarray,
        P_hat: np.ndarray | None = None,
        terms: MotionTerms | None = None,
    ) -> np.ndarray:
        self.sync_model(self._estimate(P_hat))
        return super().link_acceleration(q, dq, tau_s, P_hat, terms)

    def parameter_rate(self, t: float, terms: MotionTerms) -> np.ndarray:
        """``P_hat' = -Gamma^-1 Y^T L r_l``, eq. (31)."""
        assert terms.Y is not None
        return -self.gamma_inv * (terms.Y.T @ (terms.L @ terms.r))

    def native_spec(self) -> NativeSpec | None:
        """Kernel ``ADAPTIVE`` (control.hpp, eqs. (25), (31)) for this exact class, else None."""
        if type(self) is not AdaptiveMotionStage:
            return None
        b = self.basis
        arrays = self._gain_arrays()
        arrays.update(
            P0=self._P0,
            gamma_inv=self.gamma_inv,
            independent=[] if b is None else b.independent.tolist(),
            dependent=[] if b is None else b.dependent.tolist(),
            beta=np.zeros((0, 0)) if b is None else b.beta,
        )
        return NativeSpec("ADAPTIVE", arrays)


__all__ = [
    "AdaptiveMotionStage",
    "ConstrainedMotionStage",
    "MotionTerms",
    "RigidMotionStage",
]
