"""The rigid-model baseline of Section 4: ``u = tau_sd`` from (17) on ``D + I_m``, ``C + B_m``.

Fed the link angles (Fig. 7: the paper reports instability) or the rotor
angles (Fig. 8: stable, oscillating) as "q".
"""

from __future__ import annotations

from flexjoint import native
from flexjoint.controllers.base import ControlOutput
from flexjoint.controllers.composed import ComposedController
from flexjoint.controllers.motion import RigidMotionStage
from flexjoint.controllers.native_step import NativeStep, native_reason
from flexjoint.controllers.state import ControllerState
from flexjoint.exceptions import ControllerError
from flexjoint.plant.measurement import Measurement, RotorMeasurement

FEEDBACKS: tuple[str, ...] = ("link", "rotor")


class RigidBaselineController(ComposedController):
    """Apply the rigid-model motion stage's torque directly (no torque loop): ``u = tau_sd``.

    Parameters
    ----------
    motion
        A :class:`~flexjoint.controllers.motion.RigidMotionStage` ((17) on ``D + I_m``,
        ``C + B_m``).
    feedback
        ``"link"`` (q_l, q_l') or ``"rotor"`` (q_m, q_m') as the "q" of the rigid law.
    period
        Control period [s].
    backend
        ``"auto"``, ``"native"`` or ``"python"``, as for
        :class:`~flexjoint.controllers.two_stage.TwoStageController`.
    """

    def __init__(
        self,
        motion: RigidMotionStage,
        feedback: str = "link",
        period: float = 1e-3,
        *,
        backend: str = "auto",
    ) -> None:
        if feedback not in FEEDBACKS:
            raise ControllerError(f"unknown feedback {feedback!r}; use one of {FEEDBACKS}")
        if not isinstance(motion, RigidMotionStage):
            raise ControllerError(
                f"the rigid baseline needs a RigidMotionStage, got {type(motion).__name__}"
            )
        if feedback == "rotor" and motion.robot.has_rigid:
            raise ControllerError(
                f"rotor feedback needs q_m of every joint, but joints "
                f"{list(motion.robot.rigid_joints)} are rigid (a rigid joint whose rotor angle "
                "a controller asks for has no rotor state); use feedback='link'"
            )
        self.motion = motion
        self.feedback = feedback
        self.uses_rotor_angles = feedback == "rotor"
        self.period = float(period)
        self.backend = backend
        use = native.resolve_backend(backend, native_reason(motion), "RigidBaselineController")
        self._native = (
            NativeStep(motion, None, self.period, self.uses_rotor_angles) if use else None
        )
        self.reset()

    def reset(self) -> None:  # noqa: D102
        self._restart()

    def _step_python(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState]:
        """One tick in Python: ``u = tau_sd`` of (17) on the rigid model (the reference)."""
        m = measurement
        if self.uses_rotor_angles:
            if not isinstance(m, RotorMeasurement):
                raise ControllerError("rotor feedback needs a RotorMeasurement (q_m, q_m')")
            q, dq = m.qm, m.dqm
        else:
            q, dq = m.q, m.dq
        terms = self.motion.desired_torque(m.t, q, dq, state.z, state.P_hat)
        extras = {"z": state.z.copy()}
        new = self.motion.advance(state, self.period, m.lam, terms)
        return ControlOutput(terms.tau_sd, terms.tau_sd, None, terms.lam_d, extras), new


__all__ = ["FEEDBACKS", "RigidBaselineController"]
