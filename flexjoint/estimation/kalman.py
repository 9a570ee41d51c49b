"""The model-based filter: a steady-state Kalman filter on the controller's own model.

Per flexible joint the state is ``(q_l, q_l', tau_s, tau_s')`` (so also the rotor's
``q_m = q_l + tau_s / K_s`` and ``q_m'``, (3)); per constraint row the error ``b`` of
the model's multiplier (:mod:`.linear`). One period of the prediction integrates
the controller's model under the torque ``u`` sent (one Runge-Kutta step):
``q_l''`` from the KKT system of (1), (8) at the estimate, which is (15)'s
(:func:`~flexjoint.system.projected.model_dynamics`, Remark 2), and ``tau_s''`` from the
rotor equation (16). The update adds each joint's steady-state gain (of its linear
block, where ``q_l''`` is an input) times the innovation of the encoder and the
torque sensor, and the rows' gain times that of the force sensor. The estimated
``lambda`` is the model's multiplier at the estimated state plus ``b``, and
``lambda'`` the model's, differenced along the model's motion over half a period
either side (no noise of the force sensor reaches it).

**Delay of D ticks.** The reading at tick k is of tick ``k - D``. The filter keeps
its estimate of tick ``k - D`` (the *lagged* estimate): each tick it predicts that
one period with the torque sent then, updates it with the reading, and then
predicts ``D`` periods ahead with the torques sent since (its state's ``sent``),
which gives the estimate of tick k the controller uses (the standard
re-propagation of a delayed measurement; e.g. Simon, *Optimal State Estimation*,
2006, sec. 10.5). While ``k <= D`` the sensors hold their first reading, so the
lagged estimate stays at tick 0 and is predicted ``k`` periods ahead.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from flexjoint import native
from flexjoint.estimation.base import Estimator, EstimatorState
from flexjoint.estimation.errors import EstimatorError
from flexjoint.estimation.linear import force_blocks, joint_blocks
from flexjoint.estimation.settings import KalmanFilter
from flexjoint.native.losses import link_friction_arrays
from flexjoint.plant.measurement import Measurement
from flexjoint.sensors import lanes
from flexjoint.system.projected import model_dynamics

if TYPE_CHECKING:
    from flexjoint.system.constrained_robot import ConstrainedRobot


def _variances(settings: KalmanFilter, n: int, kappa: int, period: float) -> dict[str, np.ndarray]:
    """Per element ``noise^2 + d^2 / 12`` of ``q``, ``tau_s``, ``lam`` (or the overrides)."""
    ln = lanes(settings.sensors, n, kappa, period)
    var = ln.noise**2 + ln.step**2 / 12.0
    o = ln.offsets()
    out = {}
    for signal, override, unit in (
        ("q", settings.q_variance, "rad^2"),
        ("tau_s", settings.tau_variance, "N^2 m^2"),
        ("lam", settings.lam_variance, "lambda^2"),
    ):
        v = var[slice(*o[signal])]
        if override is not None:
            v = np.full(v.shape, override)
        elif not np.all(v > 0):
            name = {"q": "q_variance", "tau_s": "tau_variance", "lam": "lam_variance"}[signal]
            raise EstimatorError(
                f"sensors.{signal} reads {signal} exactly (no noise, no quantisation), so the "
                f"Kalman filter's measurement variance would be 0; give the sensor its noise or "
                f"KalmanFilter({name}=...) > 0 [{unit}]"
            )
        out[signal] = v
    return out


class KalmanEstimator(Estimator):
    """:class:`~flexjoint.estimation.settings.KalmanFilter` bound to a controller's model.

    Parameters
    ----------
    settings
        The filter's settings (its sensors give the covariances and the delay).
    system
        The controller's model (never the plant's object).
    period
        Control period T [s].
    backend
        ``"auto"`` (the compiled filter of ``cpp/include/flexjoint/kalman.hpp`` where
        the kernels cover the model, else this module's), ``"native"`` (or
        :class:`~flexjoint.native.NativeUnavailableError`) or ``"python"``.
        :attr:`native` says which runs; both give the same estimates to rounding
        (tests/test_estimation_native.py).

    Raises
    ------
    EstimatorError
        A joint of the model is rigid (it has no spring, so no torque sensor), or a
        measurement variance would be 0.
    """

    def __init__(
        self,
        settings: KalmanFilter,
        system: ConstrainedRobot,
        period: float,
        backend: str = "auto",
    ) -> None:
        robot = system.robot
        if robot.has_rigid:
            raise EstimatorError(
                f"the Kalman filter needs a spring and a joint torque sensor on every joint, but "
                f"joints {list(robot.rigid_joints)} are rigid; use estimator='savgol' "
                "(model-free) on this arm"
            )
        n, k = system.n, system.kappa
        super().__init__(settings, n, n, k, period)
        self.system = system
        self.joint_names = tuple(robot.joint_names)
        var = _variances(settings, n, k, period)
        self.joints = joint_blocks(
            robot.stiffness,
            robot.rotor_inertia,
            robot.rotor_damping,
            period,
            np.full(n, settings.acceleration_noise),
            np.full(n, settings.torque_noise),
            var["q"],
            var["tau_s"],
            None if settings.acceleration_bias is None else np.full(n, settings.acceleration_bias),
        )
        #: States per joint: 4, or 5 with the model's error in q_l'' (``acceleration_bias``).
        self.size = self.joints.Phi.shape[1]
        drift = settings.force_noise
        if drift is None:
            drift = 0.01 * np.sqrt(var["lam"])
        self.forces = force_blocks(np.broadcast_to(drift, (k,)), var["lam"])
        #: Steady-state gains (n, size, 2) of the joints and (kappa, 1, 1) of the rows.
        self.joint_gain = self.joints.steady_gain()
        self.force_gain = self.forces.steady_gain()[:, 0, 0]
        self._data = robot.model.createData()
        self._drive = (robot.stiffness, robot.rotor_inertia, robot.rotor_damping)
        use = native.resolve_backend(backend, native.unsupported_reason(system), "KalmanFilter")
        #: The compiled filter (``flexjoint._native_kernels.KalmanFilter``), or None.
        self.kernel: Any = self._compiled() if use else None

    @property
    def native(self) -> bool:
        """True when the compiled filter runs each tick."""
        return self.kernel is not None

    def _compiled(self) -> Any:
        """The compiled filter on the same model, drives, gains and delay."""
        module = native.loader.require_control_module()
        K, Im, Bm = self._drive
        arrays: dict[str, Any] = {
            "K_s": K,
            "I_m": Im,
            "B_m": Bm,
            "joint_gain": self.joint_gain.reshape(self.n * self.size, 2),
            "force_gain": self.force_gain,
            "size": self.size,
            "delay": self.delay,
            "period": self.period,
            **link_friction_arrays(self.system.robot),  # the motion stage's, named alike
        }
        description = native.system_description(self.system).to_native(module)
        return module.KalmanFilter(description, arrays)

    def initial(self) -> EstimatorState:  # noqa: D102
        x = np.zeros(self.size * self.n + self.kappa)
        return EstimatorState(0, x, np.zeros((self.delay + 1, self.n)))

    def rate(self, s: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``s'`` (n, size) and ``lambda_model`` (kappa,) at joints ``s`` under ``u`` (n,)."""
        a, lam = model_dynamics(self.system, self._data, s[:, 0], s[:, 1], s[:, 2])
        rates = [s[:, 1], a, s[:, 3]]
        if self.size == 5:  # the model's error in q_l'', constant over the period
            a = a + s[:, 4]
            rates[1] = a
        K, Im, Bm = self._drive
        ddtau = (K / Im) * (u - Im * a - Bm * s[:, 1] - s[:, 2]) - (Bm / Im) * s[:, 3]
        rates.append(ddtau)
        if self.size == 5:
            rates.append(np.zeros(self.n))
        return np.stack(rates, axis=1), lam

    def predict(self, s: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The joints ``s`` (n, size) a period on under the torque ``u`` (n,).

        One classical Runge-Kutta step of the model (four solves of the KKT system):
        the link acceleration is re-evaluated within the period, which a stiff spring
        on a light link needs (Panda's wrist: ``sqrt(K_s / D_jj) T`` about 0.6).
        """
        h = self.period
        k1 = self.rate(s, u)[0]
        k2 = self.rate(s + 0.5 * h * k1, u)[0]
        k3 = self.rate(s + 0.5 * h * k2, u)[0]
        k4 = self.rate(s + h * k3, u)[0]
        return s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def force(self, s: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``lambda_model`` and its rate (kappa,) at ``s`` under ``u``: central, along ``s'``."""
        ds, lam = self.rate(s, u)
        h = 0.5 * self.period
        plus, minus = self.rate(s + h * ds, u)[1], self.rate(s - h * ds, u)[1]
        return lam, (plus - minus) / (2.0 * h)

    def estimate(self, m: Measurement, state: EstimatorState) -> tuple[Measurement, EstimatorState]:  # noqa: D102
        self.check_readings(m)
        if self.kernel is not None:
            out = self.kernel.estimate(
                state.tick, m.q, m.dq, m.tau_s, m.dtau_s, m.lam, state.x, state.sent
            )
            if out is not None:  # None: dPsi/dq^2 singular, Python says so below
                n, k = self.n, self.kappa
                q, dq, tau_s, dtau_s = out[: 4 * n].reshape(4, n)
                lam, dlam = out[4 * n : 4 * n + k], out[4 * n + k : 4 * n + 2 * k]
                est = Measurement(m.t, q, dq, tau_s, dtau_s, lam, dlam)
                return est, EstimatorState(state.tick + 1, out[4 * n + 2 * k :], state.sent)
        return self._estimate_python(m, state)

    def _estimate_python(
        self, m: Measurement, state: EstimatorState
    ) -> tuple[Measurement, EstimatorState]:
        """:meth:`estimate` in Python (the reference of the compiled filter)."""
        k, D, n = state.tick, self.delay, self.n
        if k == 0:  # the first reading is the estimate of tick 0
            s = np.zeros((n, self.size))
            s[:, :4] = np.stack((m.q, m.dq, m.tau_s, m.dtau_s), axis=1)
            b = m.lam - self.rate(s, state.sent[-1])[1]
        else:
            s, b = state.x[: self.size * n].reshape(n, self.size), state.x[self.size * n :]
            if k > D:  # a new reading, of tick k - D: predict the lagged estimate to it, update
                s = self.predict(s, state.sent[0])
                innovation = np.stack((m.q - s[:, 0], m.tau_s - s[:, 2]), axis=1)
                s = s + (self.joint_gain @ innovation[:, :, None])[:, :, 0]
                b = b + self.force_gain * (m.lam - self.rate(s, state.sent[0])[1] - b)
        lagged = np.concatenate((s.ravel(), b))
        ahead = min(k, D)
        for u in state.sent[D + 1 - ahead :]:
            s = self.predict(s, u)
        lam, dlam = self.force(s, state.sent[-1])
        out = Measurement(m.t, s[:, 0], s[:, 1], s[:, 2], s[:, 3], lam + b, dlam)
        return out, EstimatorState(k + 1, lagged, state.sent)


__all__ = ["KalmanEstimator"]
