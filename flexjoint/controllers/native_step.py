"""The compiled controller step behind the controllers' ``backend`` option (issue 5).

:class:`NativeStep` keeps a copy of a motion stage (its model, partition, gains
and rotor arrays), of the torque stage and of the differencing memory in
``flexjoint._native_control`` and runs one tick of
:class:`~flexjoint.controllers.two_stage.TwoStageController` (``"difference"``
derivatives) or :class:`~flexjoint.controllers.rigid.RigidBaselineController`
per call. The Python step stays the reference; the tests pin the two together.

The copy is taken at ``reset()``: change a stage's model, gains or drives, then
call ``reset()``. ``motion.z`` and ``motion.P_hat`` stay Python's: each native
tick reads them and leaves fresh arrays there, like the Python step. The
adaptive stage's Pinocchio inertias (``motion.robot.model``) are brought up to
``P_hat`` lazily, when ``motion.robot`` is next read (see
:class:`~flexjoint.controllers.motion.AdaptiveMotionController`). The reference
is evaluated in Python (every :class:`~flexjoint.trajectories.Trajectory`
works), except a plain :class:`~flexjoint.trajectories.Polynomial` under a plain
:class:`~flexjoint.controllers.reference.ConstrainedReference`, which the kernel
evaluates itself by the same formula.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import native
from ..exceptions import ControllerError
from ..measurement import Measurement, RotorMeasurement
from ..trajectories import Polynomial
from .base import ControlOutput
from .motion import AdaptiveMotionController, ConstrainedMotionController, RigidMotionController
from .reference import ConstrainedReference
from .torque import JointTorqueController, RobustTorqueController

#: Motion stage classes the kernel reproduces, with their codes (control.cpp ``MotionKind``).
MOTION_KINDS: dict[type, int] = {
    ConstrainedMotionController: 0,
    RigidMotionController: 1,
    AdaptiveMotionController: 2,
}
#: Torque stage codes (control.cpp ``TorqueLaw``): plain (20), robust (40), robust (30).
PLAIN, PER_PARAMETER, SINGLE = 0, 1, 2


def native_reason(
    motion: ConstrainedMotionController,
    torque: JointTorqueController | None = None,
    derivatives: str = "difference",
) -> str | None:
    """Why the kernel cannot reproduce this controller's step (None when it can).

    Only the exact classes of :data:`MOTION_KINDS` and the two torque stages are
    covered (a subclass may change any method), with ``"difference"`` derivatives,
    on a constrained robot that :func:`flexjoint.native.unsupported_reason` accepts.
    """
    if derivatives != "difference":
        return f"derivatives={derivatives!r} runs in Python only (the kernel has 'difference')"
    if type(motion) not in MOTION_KINDS:
        return (
            f"motion stage {type(motion).__name__} is not one of "
            f"{[c.__name__ for c in MOTION_KINDS]} (subclasses run in Python)"
        )
    if torque is not None and type(torque) not in (JointTorqueController, RobustTorqueController):
        return (
            f"torque stage {type(torque).__name__} is not JointTorqueController or "
            "RobustTorqueController (subclasses run in Python)"
        )
    return native.unsupported_reason(motion.model)


class NativeStep:
    """One controller's compiled step.

    Parameters
    ----------
    owner
        The controller (its ``_prev`` differencing memory is handed over when
        Python and native steps alternate).
    motion
        The motion stage (one of :data:`MOTION_KINDS`).
    torque
        The torque stage, or None for the rigid baseline (``u = tau_sd``).
    period
        Control period T [s].
    rotor_feedback
        Rigid baseline only: feed ``q_m, q_m'`` as "q" (else ``q_l, q_l'``).
    """

    def __init__(
        self,
        owner: Any,
        motion: ConstrainedMotionController,
        torque: JointTorqueController | None,
        period: float,
        rotor_feedback: bool = False,
    ) -> None:
        self.owner = owner
        self.motion = motion
        self.torque = torque
        self.period = float(period)
        self.rotor_feedback = bool(rotor_feedback)
        self.adaptive = motion if isinstance(motion, AdaptiveMotionController) else None
        self.owned = False  # True while the kernel holds the differencing memory
        self._kernel: Any = None

    def build(self) -> None:
        """(Re)build the kernel from the Python stages; clears its differencing memory."""
        module = native.control_module()
        if module is None:  # pragma: no cover - the owner checked availability
            raise native.NativeUnavailableError(str(native.unavailable_reason()))
        motion, torque = self.motion, self.torque
        g, robot = motion.gains, motion.model.robot
        kernel = module.Controller(
            native.system_arrays(motion.model),
            MOTION_KINDS[type(motion)],
            self.rotor_feedback,
            g.K_lD,
            g.Lambda_l,
            g.k_I,
            self.period,
            robot.rotor_inertia,
            robot.rotor_damping,
        )
        if isinstance(motion, AdaptiveMotionController):
            b = motion.basis
            kernel.set_adaptive(
                motion._P0,
                motion.gamma_inv,
                [] if b is None else b.independent.tolist(),
                [] if b is None else b.dependent.tolist(),
                np.zeros((0, 0)) if b is None else b.beta,
            )
            kernel.set_parameters(motion.P_hat)
        self.robust = isinstance(torque, RobustTorqueController)
        if torque is not None:
            none = np.zeros(0)
            if isinstance(torque, RobustTorqueController):
                law = SINGLE if torque.law == "single" else PER_PARAMETER
                rho, eps = torque.rho, torque.epsilon
            else:
                law, rho, eps = PLAIN, none, none
            tg = torque.gains
            kernel.set_torque(law, torque.P_t, tg.K_tD, tg.Lambda_t, rho, eps)
        o = kernel.layout()
        self._u, self._tau, self._d1, self._d2 = (slice(o[i], o[i] + kernel.n) for i in range(4))
        self._z0, self._z1 = slice(o[4], o[5]), slice(o[5], o[6])
        self._du, self._P0, self._P1 = slice(o[6], o[7]), slice(o[7], o[8]), slice(o[8], o[9])
        self._kernel = kernel
        self._reference: ConstrainedReference | None = None
        self._trajectory: Any = None
        self.owned = True

    def _configure_reference(self) -> None:
        ref = self.motion.reference
        traj = ref.trajectory
        self._reference, self._trajectory = ref, traj
        self._poly = type(ref) is ConstrainedReference and type(traj) is Polynomial
        if isinstance(traj, Polynomial) and self._poly:
            self._kernel.set_polynomial(
                traj._derivative_rows, traj.start, traj.goal, float(traj.duration)
            )

    def _acquire(self) -> None:
        """Take over after Python steps: their differencing memory and parameter estimate."""
        prev = getattr(self.owner, "_prev", None)
        n = self._kernel.n
        if prev is None:
            self._kernel.set_prev(False, np.zeros(n), np.zeros(n))
        else:
            self._kernel.set_prev(True, prev[0], prev[1])
        if self.adaptive is not None:
            self._kernel.set_parameters(self.adaptive.P_hat)  # Python synced its model to it
        self.owned = True

    def release(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Hand the differencing memory back to Python (``(tau_sd, tau_sd')`` or None)."""
        self.owned = False
        has, tau, d1 = self._kernel.get_prev()
        return (tau, d1) if has else None

    def _call(self, m: Measurement) -> tuple[np.ndarray, Any] | None:
        """The kernel's flat output and ``lam_d``; None where it found dPsi/dq^2 singular."""
        motion = self.motion
        ref = motion.reference
        if ref is not self._reference or ref.trajectory is not self._trajectory:
            self._configure_reference()
        if not self.owned:
            self._acquire()
        t = m.t
        lam_d = ref.force(t)
        try:
            out = self._kernel.step(
                m,
                None if self._poly else ref.motion(t),
                lam_d,
                motion.z,
                None if self.adaptive is None else self.adaptive.P_hat,
            )
        except (ValueError, TypeError) as exc:  # the kernel's shape checks
            raise ControllerError(
                f"the measurement does not fit this controller ({motion.model.n} joints, "
                f"{motion.model.kappa} constraint rows): {exc}"
            ) from None
        if out is None:
            return None
        motion.z = out[self._z1]
        return out, lam_d

    def step(self, m: Measurement) -> ControlOutput:
        """:meth:`TwoStageController.step <flexjoint.controllers.TwoStageController.step>`.

        Where the kernel finds ``dPsi/dq^2`` singular (it changes nothing then), the
        owner's Python step runs this tick: it raises the Python
        :class:`~flexjoint.exceptions.SingularConstraintError`, or, at the edge of the
        test, computes what Python computes.
        """
        res = self._call(m)
        if res is None:
            return self.owner._step_python(m)
        out, lam_d = res
        if self.robust:
            extras = {
                "delta_u": out[self._du],
                "z": out[self._z0],
                "tau_sd_dot": out[self._d1],
                "tau_sd_ddot": out[self._d2],
            }
        else:
            extras = {"z": out[self._z0], "tau_sd_dot": out[self._d1], "tau_sd_ddot": out[self._d2]}
        if self.adaptive is not None:
            extras["P_hat"] = out[self._P0]
            self.adaptive.P_hat = self.adaptive._stale_P = out[self._P1]
        return ControlOutput(out[self._u], out[self._tau], None, lam_d, extras)

    def step_rigid(self, m: Measurement) -> ControlOutput:
        """:meth:`RigidBaselineController.step <flexjoint.controllers.RigidBaselineController>`.

        A singular ``dPsi/dq^2`` is handled as in :meth:`step`.
        """
        if self.rotor_feedback and not isinstance(m, RotorMeasurement):
            raise ControllerError("rotor feedback needs a RotorMeasurement (q_m, q_m')")
        res = self._call(m)
        if res is None:
            return self.owner._step_python(m)
        out, lam_d = res
        tau = out[self._tau]
        return ControlOutput(tau, tau, None, lam_d, {"z": out[self._z0]})


__all__ = ["MOTION_KINDS", "NativeStep", "native_reason"]
