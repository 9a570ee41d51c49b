"""The two-stage controller: a motion stage feeding a torque stage (Fig. 1).

The torque stage needs ``tau_sd'`` and ``tau_sd''``. Two honest sources (SPEC 5):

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

``backend`` picks the Python step or the compiled one
(:mod:`~flexjoint.controllers.native_step`), which reproduces it to rounding
for the built-in stages with ``"difference"`` derivatives (``tau_sd`` to about
1e-15; the differences amplify that by 1/T and 1/T^2, see
tests/test_native_control.py).
"""

from __future__ import annotations

import numpy as np

from .. import native
from ..exceptions import ControllerError, GainError
from ..measurement import Measurement
from .base import Controller, ControlOutput
from .gains import GainCheck, check_gains
from .motion import ConstrainedMotionController
from .native_step import NativeStep, native_reason
from .torque import JointTorqueController

DERIVATIVES: tuple[str, ...] = ("model", "difference")


class TwoStageController(Controller):
    """Constrained motion controller + joint torque controller.

    Parameters
    ----------
    motion
        A motion stage (known-parameter (17) or adaptive (25)).
    torque
        A torque stage (20) or robust (28).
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
    """

    def __init__(
        self,
        motion: ConstrainedMotionController,
        torque: JointTorqueController,
        *,
        period: float = 1e-3,
        derivatives: str = "difference",
        jet_step: float = 2e-4,
        allow_unstable_gains: bool = False,
        backend: str = "auto",
    ) -> None:
        if derivatives not in DERIVATIVES:
            raise ControllerError(f"unknown derivatives={derivatives!r}; use one of {DERIVATIVES}")
        if not (np.isfinite(period) and period > 0):
            raise ControllerError(f"period must be finite and > 0 [s], got {period!r}")
        if motion.model.n != torque.model.n:
            raise ControllerError(
                f"motion stage has {motion.model.n} joints, torque stage {torque.model.n}"
            )
        self.gain_check: GainCheck = check_gains(motion.gains, torque.gains)
        if not self.gain_check.ok and not allow_unstable_gains:
            raise GainError(
                f"{self.gain_check}; raise Lambda_t or K_tD or K_lD, or pass "
                "allow_unstable_gains=True to build it anyway"
            )
        self.motion = motion
        self.torque = torque
        self.period = float(period)
        self.derivatives = derivatives
        self.jet_step = float(jet_step)
        self.backend = backend
        use = native.resolve_backend(
            backend, native_reason(motion, torque, derivatives), "TwoStageController"
        )
        self._native = NativeStep(self, motion, torque, self.period) if use else None
        self.reset()

    @property
    def native(self) -> bool:
        """True when :meth:`step` runs the compiled kernel."""
        return self._native is not None

    def reset(self) -> None:  # noqa: D102
        self.motion.reset()
        self.torque.reset()
        self._prev: tuple[np.ndarray, np.ndarray] | None = None
        if self._native is not None:
            self._native.build()

    # ---------------------------------------------------------------- parts
    def _model_derivatives(
        self, m: Measurement, ddq: np.ndarray, tau_sd: np.ndarray, lam_d: np.ndarray, P_rate
    ) -> tuple[np.ndarray, np.ndarray]:
        motion, h = self.motion, self.jet_step
        q, dq = m.q, m.dq
        a_p = motion.link_acceleration(
            q + h * dq + 0.5 * h * h * ddq, dq + h * ddq, m.tau_s + h * m.dtau_s
        )
        a_m = motion.link_acceleration(
            q - h * dq + 0.5 * h * h * ddq, dq - h * ddq, m.tau_s - h * m.dtau_s
        )
        dddq = (a_p - a_m) / (2 * h)
        dz = m.lam - lam_d
        P = motion.parameters

        def at(s: float) -> np.ndarray:
            qs = q + s * dq + (s * s / 2) * ddq + (s**3 / 6) * dddq
            vs = dq + s * ddq + (s * s / 2) * dddq
            zs = motion.z + s * dz + (s * s / 2) * m.dlam
            Ps = None if P is None else P + s * P_rate
            return motion.desired_torque(m.t + s, qs, vs, zs, Ps).tau_sd

        f_p, f_m = at(h), at(-h)
        return (f_p - f_m) / (2 * h), (f_p - 2 * tau_sd + f_m) / (h * h)

    def _difference_derivatives(self, tau_sd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        T = self.period
        if self._prev is None:
            d1 = np.zeros_like(tau_sd)
            d2 = np.zeros_like(tau_sd)
        else:
            prev_tau, prev_d1 = self._prev
            d1 = (tau_sd - prev_tau) / T
            d2 = (d1 - prev_d1) / T
        self._prev = (tau_sd.copy(), d1)
        return d1, d2

    def step(self, measurement: Measurement) -> ControlOutput:
        """One control tick: ``tau_sd`` from the motion stage, then ``u``."""
        if self._native is not None:
            return self._native.step(measurement)
        return self._step_python(measurement)

    def _step_python(self, measurement: Measurement) -> ControlOutput:
        """The reference step in Python (the native one reproduces it)."""
        if self._native is not None and self._native.owned:
            self._prev = self._native.release()
        m = measurement
        motion = self.motion
        terms = motion.desired_torque(m.t, m.q, m.dq, motion.z)
        ddq = motion.link_acceleration(m.q, m.dq, m.tau_s, terms)
        P_rate = motion.parameter_rate(m.t, terms)
        if self.derivatives == "model":
            d1, d2 = self._model_derivatives(m, ddq, terms.tau_sd, terms.lam_d, P_rate)
        else:
            d1, d2 = self._difference_derivatives(terms.tau_sd)
        u, extras = self.torque.control(m, terms.tau_sd, d1, d2, ddq)
        extras = {**extras, "z": motion.z.copy(), "tau_sd_dot": d1, "tau_sd_ddot": d2}
        if motion.parameters is not None:
            extras["P_hat"] = motion.parameters.copy()
        motion.advance(self.period, m.lam, terms, P_rate)
        return ControlOutput(u, terms.tau_sd, None, terms.lam_d, extras)

    def desired_configuration(self, t: float) -> np.ndarray:
        """``q_d = [q_d^1; sigma(q_d^1)]`` (n,) [rad] at t."""
        return self.motion.reference.full_configuration(t)

    def desired_configurations(self, times: np.ndarray) -> np.ndarray:
        """``q_d`` (N, n) [rad] at each of ``times`` (N,) [s], in one batch."""
        return self.motion.reference.full_configurations(times)


__all__ = ["DERIVATIVES", "TwoStageController"]
