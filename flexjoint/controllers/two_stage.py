"""The two-stage controller: a motion stage feeding a torque stage (Fig. 1).

The torque stage needs ``tau_sd'`` and ``tau_sd''``. Honest sources (docs/signals.md):

* ``"difference"`` (default): backward differences of ``tau_sd`` across control
  ticks (what a plain digital controller does; lags by about one period, but
  stays unbiased when the model is wrong).
* ``"model"``: the chain rule through the controller's own model.
  ``tau_sd`` is a function of ``(t, q, q', z, P_hat)``; along the motion
  predicted by the model (``q''`` from (15), ``q'''`` by differentiating it
  along the measured ``tau_s'``, ``z' = lambda - lambda_d``, ``z'' = lambda'``,
  the update law for ``P_hat``), ``tau_sd(t + s)`` is evaluated at
  ``s = -h, 0, +h`` and differenced (central, error O(h^2)). Exact when the
  model is right; with a wrong model the predicted ``q''`` is not zero at rest,
  which biases the equilibrium (see docs/results.md).
* ``"model-backward"``: the same chain rule, ``tau_sd(t + s)`` at ``s = 0, -h, -2h``
  (one-sided, error O(h) in ``tau_sd''``), so that it never looks past the tick:
  at the ends of a reference that is only C^2 there (erratum 6) the central jet
  straddles the jump of ``q_d'''`` and puts ``jump / h`` into ``tau_sd''``. Meant for
  the estimated signals of an estimator (docs/estimation.md).

``backend`` picks the Python step or the compiled one
(:mod:`~flexjoint.controllers.native_step`), which reproduces it to rounding
for the built-in stages (``tau_sd`` to about 1e-15; the differences amplify that by
1/T and 1/T^2, the model's jets by 1/h and 1/h^2: tests/test_native_control.py,
tests/test_native_model_derivatives.py). With an estimator, the estimator runs
first and the step (either) reads its estimate. Both are functions ``(measurement, state) ->
(output, state)`` of one :class:`~flexjoint.controllers.state.ControllerState`
(``z``, ``P_hat``, the differencing memory) that the controller owns.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint import native
from flexjoint.controllers.base import ControlOutput
from flexjoint.controllers.composed import ComposedController
from flexjoint.controllers.errors import GainError
from flexjoint.controllers.gains import GainCheck, check_gains
from flexjoint.controllers.native_step import NativeStep, native_reason
from flexjoint.controllers.stages import MotionStage, TorqueStage
from flexjoint.controllers.state import ControllerState
from flexjoint.controllers.tuning.sampled import reference_configurations
from flexjoint.estimation.base import Estimator, EstimatorState
from flexjoint.estimation.errors import EstimatorError
from flexjoint.exceptions import ControllerError
from flexjoint.plant.measurement import Measurement

DERIVATIVES: tuple[str, ...] = ("model", "difference", "model-backward")
#: The estimated signals a controller with an estimator logs, as ``est_<name>``.
ESTIMATED: tuple[str, ...] = ("q", "dq", "tau_s", "dtau_s", "lam", "dlam")


class TwoStageController(ComposedController):
    """A motion stage (17)/(25) feeding a torque stage (20)/(28) (Fig. 1).

    Parameters
    ----------
    motion
        A :class:`~flexjoint.controllers.stages.MotionStage` (known-parameter (17),
        adaptive (25), or one of your own).
    torque
        A :class:`~flexjoint.controllers.stages.TorqueStage` ((20), robust (28), or
        one of your own).
    period
        Control period [s].
    derivatives
        ``"model"`` or ``"difference"`` (see the module docstring).
    jet_step
        Step h [s] of the model-based differencing.
    allow_unstable_gains
        Build even if the gains violate Lemma 1 (otherwise :class:`GainError`).
    backend
        ``"auto"`` (the compiled step where it reproduces this one, else Python),
        ``"native"`` (or :class:`~flexjoint.native.NativeUnavailableError`) or
        ``"python"``. :attr:`native` says which runs; the native copy of the
        stages is taken at :meth:`reset`.
    estimator
        The estimation stage between the sensors and the stages
        (:class:`~flexjoint.estimation.base.Estimator`, bound to this controller's
        model; docs/estimation.md), or None: the stages read the sensors directly.
        The estimator runs before the stages on either backend (the Kalman filter
        compiled where the kernels are built: ``estimator.native``).
    """

    def __init__(
        self,
        motion: MotionStage,
        torque: TorqueStage,
        *,
        period: float = 1e-3,
        derivatives: str = "difference",
        jet_step: float = 2e-4,
        allow_unstable_gains: bool = False,
        backend: str = "auto",
        estimator: Estimator | None = None,
    ) -> None:
        if derivatives not in DERIVATIVES:
            raise ControllerError(f"unknown derivatives={derivatives!r}; use one of {DERIVATIVES}")
        if not (np.isfinite(period) and period > 0):
            raise ControllerError(f"period must be finite and > 0 [s], got {period!r}")
        if not isinstance(motion, MotionStage) or not isinstance(torque, TorqueStage):
            raise ControllerError(
                f"TwoStageController needs a MotionStage and a TorqueStage, got "
                f"{type(motion).__name__} and {type(torque).__name__}"
            )
        if motion.system.n != torque.robot.n:
            raise ControllerError(
                f"motion stage has {motion.system.n} joints, torque stage {torque.robot.n}"
            )
        if not np.array_equal(motion.robot.flexible, torque.robot.flexible):
            raise ControllerError(
                f"the motion stage's model has the rigid joints {list(motion.robot.rigid_joints)}"
                f", the torque stage's {list(torque.robot.rigid_joints)}; give both one model"
            )
        if motion.robot.has_rigid and derivatives != "difference":
            raise ControllerError(
                f"derivatives={derivatives!r} needs the spring torque of every joint, but joints "
                f"{list(motion.robot.rigid_joints)} are rigid (a rigid joint whose spring torque "
                "a controller asks for); use derivatives='difference'"
            )
        _check_estimator(estimator, motion)
        self.gain_check: GainCheck = check_gains(
            motion.gains,
            torque.joint_gains(),
            system=motion.system,
            period=period,
            configurations=reference_configurations(motion.reference),
            derivatives=derivatives,
        )  # Lemma 1 and each joint's sampled loop (docs/gain_design.md)
        if not self.gain_check.ok and not allow_unstable_gains:
            raise GainError(
                f"{self.gain_check}; {self.gain_check.advice}, or pass "
                "allow_unstable_gains=True to build it anyway"
            )
        self.motion = motion
        self.torque = torque
        self.period = float(period)
        self.derivatives = derivatives
        self.jet_step = float(jet_step)
        self.backend = backend
        self.estimator = estimator
        reason = native_reason(motion, torque, derivatives)
        use = native.resolve_backend(backend, reason, "TwoStageController")
        self._native = (
            NativeStep(motion, torque, self.period, derivatives=derivatives, jet_step=jet_step)
            if use
            else None
        )
        self.reset()

    def reset(self) -> None:  # noqa: D102
        self.torque.reset()
        self._restart()
        if self.estimator is not None:
            self._state = self._state.replace(estimator=self.estimator.initial())

    def native_loop_reason(self, n: int, kappa: int, sensors: bool = False) -> str | None:
        """As :meth:`ComposedController.native_loop_reason`, with no estimator and "difference".

        The compiled step has the estimator and the model's derivatives; the whole-run
        loop does not yet.
        """
        if self.estimator is not None:
            return (
                f"the {self.estimator.name} estimator is not in the native loop yet (the "
                "Python loop calls the step and the estimator each tick, compiled where they "
                "can be)"
            )
        reason = super().native_loop_reason(n, kappa, sensors)
        if reason is None and self.derivatives != "difference":
            return (
                f"derivatives={self.derivatives!r} runs in the compiled step, not in the "
                "native loop"
            )
        return reason

    def check_sensors(self, sensors: Any) -> dict[str, Any] | None:
        """The estimator's settings for the run log, after checking it was built for ``sensors``.

        None without an estimator. Raises
        :class:`~flexjoint.estimation.errors.EstimatorError` when ``sensors`` (None: exact
        signals) delay the readings by ticks the estimator was not told about.
        """
        if self.estimator is None:
            return None
        self.estimator.check_sensors(sensors)
        return self.estimator.metadata()

    # ---------------------------------------------------------------- parts
    def _model_derivatives(
        self,
        m: Measurement,
        state: ControllerState,
        ddq: np.ndarray,
        tau_sd: np.ndarray,
        lam_d: np.ndarray,
        P_rate: np.ndarray | None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``tau_sd'``, ``tau_sd''`` by the chain rule through the model (module docstring)."""
        motion, h = self.motion, self.jet_step
        q, dq = m.q, m.dq
        P = state.P_hat
        a_p = motion.link_acceleration(
            q + h * dq + 0.5 * h * h * ddq, dq + h * ddq, m.tau_s + h * m.dtau_s, P
        )
        a_m = motion.link_acceleration(
            q - h * dq + 0.5 * h * h * ddq, dq - h * ddq, m.tau_s - h * m.dtau_s, P
        )
        dddq = (a_p - a_m) / (2 * h)
        dz = m.lam - lam_d

        def at(s: float) -> np.ndarray:
            qs = q + s * dq + (s * s / 2) * ddq + (s**3 / 6) * dddq
            vs = dq + s * ddq + (s * s / 2) * dddq
            zs = state.z + s * dz + (s * s / 2) * m.dlam
            Ps = None if P is None or P_rate is None else P + s * P_rate
            return motion.desired_torque(m.t + s, qs, vs, zs, Ps).tau_sd

        if self.derivatives == "model-backward":  # s = 0, -h, -2h: never past the tick
            f_1, f_2 = at(-h), at(-2 * h)
            return (3 * tau_sd - 4 * f_1 + f_2) / (2 * h), (tau_sd - 2 * f_1 + f_2) / (h * h)
        f_p, f_m = at(h), at(-h)
        return (f_p - f_m) / (2 * h), (f_p - 2 * tau_sd + f_m) / (h * h)

    def _difference_derivatives(
        self, tau_sd: np.ndarray, state: ControllerState
    ) -> tuple[np.ndarray, np.ndarray]:
        """Backward differences ``tau_sd'``, ``tau_sd''`` from the state's previous tick."""
        T = self.period
        if state.tau_sd_prev is None or state.tau_sd_dot_prev is None:
            return np.zeros_like(tau_sd), np.zeros_like(tau_sd)
        d1 = (tau_sd - state.tau_sd_prev) / T
        d2 = (d1 - state.tau_sd_dot_prev) / T
        return d1, d2

    def _estimated(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[Measurement, EstimatorState | None]:
        """The measurement the stages read: the estimator's estimate, or the readings."""
        est = self.estimator
        if est is None:
            return measurement, None
        if state.estimator is None:
            raise ControllerError(
                "this controller has an estimator but the state has no estimator state; "
                "start from controller.state after reset()"
            )
        return est.estimate(measurement, state.estimator)

    def _with_estimates(
        self, out: ControlOutput, new: ControllerState, m: Measurement, est_state: EstimatorState
    ) -> tuple[ControlOutput, ControllerState]:
        """``out`` with the estimates logged (``est_<name>``) and ``new`` with the torque sent."""
        assert self.estimator is not None
        extras = {**out.extras, **{f"est_{name}": getattr(m, name).copy() for name in ESTIMATED}}
        output = ControlOutput(out.u, out.tau_sd, out.q_des, out.lam_des, extras)
        return output, new.replace(estimator=self.estimator.sent(est_state, out.u))

    def _compiled_tick(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState] | None:
        """The compiled step on the estimator's estimate (which runs first, on its backend)."""
        assert self._native is not None
        m, est_state = self._estimated(measurement, state)
        res = self._native.step(m, state)
        return res if res is None or est_state is None else self._with_estimates(*res, m, est_state)

    def _step_python(
        self, measurement: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState]:
        """One tick in Python: ``tau_sd`` of (17)/(25), then ``u`` of (20)/(28) (the reference).

        With an estimator, the stages read its estimates instead of the readings.
        """
        m, est_state = self._estimated(measurement, state)
        motion = self.motion
        P = state.P_hat
        terms = motion.desired_torque(m.t, m.q, m.dq, state.z, P)
        robot = motion.robot
        if robot.has_rigid:  # docs/rigid_joints.md: rigid joints get tau_sd on their links
            f = robot.flexible_index
            tau = terms.tau_sd.copy()
            tau[f] = m.tau_s
        else:
            tau = m.tau_s
        ddq = motion.link_acceleration(m.q, m.dq, tau, P, terms)
        P_rate = motion.parameter_rate(m.t, terms)
        if self.derivatives != "difference":
            d1, d2 = self._model_derivatives(m, state, ddq, terms.tau_sd, terms.lam_d, P_rate)
        else:
            d1, d2 = self._difference_derivatives(terms.tau_sd, state)
        if robot.has_rigid:
            r = robot.rigid_index
            u = np.empty(robot.n)
            u[f], extras = self.torque.control(m, terms.tau_sd[f], d1[f], d2[f], ddq)
            u[r] = terms.tau_sd[r] + robot.rotor_damping[r] * m.dq[r]  # tau_d + B_m q'
        else:
            u, extras = self.torque.control(m, terms.tau_sd, d1, d2, ddq)
        # in the order of flexjoint.native.schema.EXTRAS (the compiled step's)
        extras = {"z": state.z.copy(), "tau_sd_dot": d1, "tau_sd_ddot": d2, **extras}
        if P is not None:
            extras["P_hat"] = P.copy()
        new = motion.advance(state, self.period, m.lam, terms, P_rate)
        new = new.replace(tau_sd_prev=terms.tau_sd, tau_sd_dot_prev=d1)
        out = ControlOutput(u, terms.tau_sd, None, terms.lam_d, extras)
        return (out, new) if est_state is None else self._with_estimates(out, new, m, est_state)


def _check_estimator(estimator: Estimator | None, motion: MotionStage) -> None:
    """Refuse an estimator that is not one, or one bound to a model of other joints."""
    if estimator is None:
        return
    if not isinstance(estimator, Estimator):
        raise EstimatorError(
            f"estimator must be a flexjoint.estimation.Estimator (two_stage(..., estimator=...) "
            f"builds one from its settings) or None, got {type(estimator).__name__}"
        )
    system = motion.system
    names = tuple(motion.robot.joint_names)
    theirs = getattr(estimator, "joint_names", names)
    if (estimator.n, estimator.kappa) != (system.n, system.kappa) or theirs != names:
        raise EstimatorError(
            f"the estimator's model has joints {list(theirs)} and {estimator.kappa} constraint "
            f"rows, the controller's {list(names)} and {system.kappa}: bind the estimator to "
            "the controller's model (two_stage(..., estimator=settings) does)"
        )


__all__ = ["DERIVATIVES", "ESTIMATED", "TwoStageController"]
