"""The estimation stage in the controller: 'none' is today's run, bad settings are refused."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from conftest import require_native

import flexjoint as fj
from flexjoint.controllers.state import ControllerState
from flexjoint.estimation import KalmanFilter, SavitzkyGolay, bind, settings_for
from flexjoint.estimation.errors import EstimatorError
from flexjoint.plant.measurement import Measurement
from flexjoint.scenarios import build
from flexjoint.scenarios.sensing import iris_sensors
from flexjoint.sensors import Channel, Sensors

# sha256 (first 32 hex digits) of the logged u, q, tau_s, lam of each run, made by the code
# of main at deec800, before the estimation stage existed (/tmp script: the same loop as
# _digest below), whose default integrator was RK4 at 1e-4 s (the runs below ask for it).
# The same machine and libraries are assumed; bits may differ elsewhere.
BEFORE = {
    ("iris-known", 0.2, "python"): "9d466f39d608e51761aac436c8639c67",
    ("iris-known-sensors", 0.2, "python"): "38df7448d334cc3d3bb8b4c6ca93f332",
    ("iris-adaptive-robust-sensors", 0.2, "auto"): "bc21fc843f5b441fd8ca501fae00346a",
    ("panda-table-sensors", 0.05, "auto"): "7988f4b94b7687ab50cb5d7c784b50b7",
    ("iris-adaptive-robust", 0.2, "auto"): "b1136548fd662f604fd1df1c0f36f178",
}


def _digest(log: fj.RunLog) -> str:
    h = hashlib.sha256()
    for s in ("u", "q", "tau_s", "lam"):
        h.update(np.ascontiguousarray(log.signals[s]).tobytes())
    return h.hexdigest()[:32]


@pytest.mark.parametrize("case", sorted(BEFORE))
def test_estimator_none_is_the_run_of_before_bit_for_bit(case: tuple[str, float, str]) -> None:
    name, duration, backend = case
    options = {"estimator": "none"} if name.endswith("-sensors") else {}
    built = build(name, duration, backend=backend, **options)
    log = built.simulate(progress=False, integrator="rk4", max_step=1e-4)
    assert _digest(log) == BEFORE[case]
    assert "estimator" not in log.metadata
    assert not any(k.startswith("est_") for k in log.extras)


def test_sensor_scenarios_take_an_estimator_and_log_its_estimates() -> None:
    b = build("iris-known-sensors", 0.05)  # the scenario's choice: the Kalman filter
    assert b.controller.derivatives == "model-backward"
    log = b.simulate(progress=False)
    assert log.metadata["estimator"]["kind"] == "kalman"
    assert log.metadata["estimator"]["delay"] == 1
    assert log.metadata["loop"] == "python" and "estimator" in log.metadata["loop_reason"]
    for s in ("q", "dq", "tau_s", "dtau_s", "lam", "dlam"):
        assert log.extras[f"est_{s}"].shape[0] == len(log)


@pytest.mark.parametrize("name", ["kalman", "savgol"])
def test_an_estimator_gives_better_rates_than_the_differenced_readings(name: str) -> None:
    b = build("iris-known-sensors", 0.6, estimator=name)
    log = b.simulate(progress=False)
    late = log.t > 0.2
    est = np.sqrt(np.mean((log.extras["est_dq"][late] - log.dq[late]) ** 2))
    raw = np.sqrt(np.mean((log.signals["meas_dq"][late] - log.dq[late]) ** 2))
    assert est < 0.5 * raw, (est, raw)


@pytest.mark.slow  # the step with an estimator runs in Python: about a second of the arm
def test_panda_on_its_table_no_longer_diverges_with_its_sensors() -> None:
    # without an estimator it diverged at t = 0.215 s (docs/results.md); 0.6 s here
    log = build("panda-table-sensors", 0.6).simulate(progress=False)
    assert log.metadata["status"] == "completed"
    assert np.abs(log.u).max() < 100.0
    late = log.t > 0.3
    assert np.abs(log.extras["est_lam"][late] - log.lam[late]).max() < 0.06  # below the sensor's


@pytest.mark.slow  # the step with an estimator runs in Python: about a second of the arm
def test_iris_with_its_sensors_commands_no_more_than_the_ideal_run() -> None:
    ideal = build("iris-known", 1.0).simulate(progress=False)
    real = build("iris-known-sensors", 1.0).simulate(progress=False)
    assert np.abs(real.u).max() <= 1.5 * np.abs(ideal.u).max()
    assert np.abs(real.q - real.q_des).max() < 1e-3


@pytest.mark.slow  # the step with an estimator runs in Python: about a second of the arm
def test_the_filter_predicts_over_the_delay_with_the_torques_sent() -> None:
    # 4 ticks of delay: the filter's q_l' is nearer the truth now than the reading of 4 ticks ago
    sensors = iris_sensors().with_delay(4)
    b = build("iris-known-sensors", 1.0, estimator="none")
    controller = fj.two_stage(
        b.controller.motion.system,
        b.controller.motion.reference,
        b.metadata["gains"],
        derivatives="model",
        estimator=KalmanFilter(sensors),
    )
    log = fj.simulate(b.plant, controller, b.x0, 1.0, sensors=sensors, progress=False)
    assert log.metadata["estimator"]["delay"] == 4
    late = log.t > 0.3
    est = np.abs(log.extras["est_tau_s"][late] - log.tau_s[late]).max()
    raw = np.abs(log.signals["meas_tau_s"][late] - log.tau_s[late]).max()
    assert est < 0.5 * raw, (est, raw)


def test_the_controller_state_carries_the_estimator_state() -> None:
    b = build("iris-known-sensors", 0.01, estimator="savgol")
    c = b.controller
    s0 = c.state
    assert isinstance(s0, ControllerState) and s0.estimator is not None and s0.estimator.tick == 0
    b.simulate(progress=False)
    assert c.state.estimator.tick == 11 and not c.state.estimator.x.flags.writeable
    assert np.any(c.state.estimator.sent[-1] != 0)  # the torque of the last tick


@pytest.mark.parametrize("estimator", ["kalman", "savgol"])
def test_the_compiled_step_runs_on_the_estimate(estimator: str) -> None:
    """backend="native": the estimator first (compiled filter or Python savgol), then the kernel.

    Replayed over the same readings, the native controller's estimates and derivatives
    equal the Python controller's to rounding (1e-9 relative, with the jets' 1/h and 1/h^2
    bounds), and its u is the Python torque stage's on them to 1e-12.
    """
    require_native()
    b = build("iris-known-sensors", 0.1, estimator="none")
    sensors = iris_sensors()
    settings = KalmanFilter(sensors) if estimator == "kalman" else SavitzkyGolay(sensors)
    pair = [
        fj.two_stage(
            b.controller.motion.system,
            b.controller.motion.reference,
            b.metadata["gains"],
            derivatives="model-backward",
            backend=backend,
            estimator=settings,
        )
        for backend in ("native", "python")
    ]
    nat, py = pair
    assert nat.native and not py.native
    assert nat.estimator.native == (estimator == "kalman") and not py.estimator.native
    log = b.simulate(progress=False)
    s = log.signals
    for k in range(len(log)):
        m = Measurement(
            float(s["t"][k]),
            *(s[f"meas_{x}"][k] for x in ("q", "dq", "tau_s", "dtau_s", "lam", "dlam")),
        )
        a, p = nat.step(m), py.step(m)
        assert list(a.extras) == list(p.extras)
        # the jets' quotients amplify rounding by 1/h and 1/h^2 (test_native_model_derivatives)
        h, tau_bar = py.jet_step, np.abs(p.tau_sd).max()
        bound = {"tau_sd_dot": 4 * tau_bar / h, "tau_sd_ddot": 8 * tau_bar / h**2}
        for key in ("est_q", "est_dq", "est_tau_s", "est_lam", "tau_sd_dot", "tau_sd_ddot"):
            scale = np.abs(p.extras[key]).max() + bound.get(key, 1e-12)
            assert np.abs(a.extras[key] - p.extras[key]).max() <= 1e-9 * scale, (k, key)
        # u: the Python torque stage on the native estimate, tau_sd, tau_sd', tau_sd''
        e = Measurement(
            m.t,
            *(a.extras[f"est_{x}"] for x in ("q", "dq", "tau_s", "dtau_s")),
            a.extras["est_lam"],
            a.extras["est_dlam"],
        )
        ddq = py.motion.link_acceleration(e.q, e.dq, e.tau_s)
        d1, d2 = a.extras["tau_sd_dot"], a.extras["tau_sd_ddot"]
        u, _ = py.torque.control(e, a.tau_sd, d1, d2, ddq)
        assert np.abs(a.u - u).max() <= 1e-12 * np.abs(u).max(), k
    assert nat.state.estimator.tick == py.state.estimator.tick == len(log)


def test_bad_estimator_settings_name_the_setting() -> None:
    s = iris_sensors()
    exact = KalmanFilter(Sensors())  # exact sensors: the variances are checked when bound
    iris = build("iris-known", 0.01).controller
    with pytest.raises(EstimatorError, match="sensors.q reads q exactly.*q_variance"):
        bind(exact, iris.motion.system, 1e-3)
    for bad in (0.0, -1.0, float("nan"), "1"):
        with pytest.raises(EstimatorError, match="acceleration_noise"):
            KalmanFilter(s, acceleration_noise=bad)  # type: ignore[arg-type]
    with pytest.raises(EstimatorError, match="acceleration_bias"):
        KalmanFilter(s, acceleration_bias=0.0)
    with pytest.raises(EstimatorError, match="no option"):
        settings_for("kalman", s, bias=1.0)
    with pytest.raises(EstimatorError, match="tau_variance"):
        KalmanFilter(s, tau_variance=-1e-4)
    with pytest.raises(EstimatorError, match="needs the sensors"):
        KalmanFilter(None)  # type: ignore[arg-type]
    with pytest.raises(EstimatorError, match="same delay"):
        KalmanFilter(Sensors(q=Channel(noise=1e-5, delay=1), tau_s=Channel(noise=0.01)))
    with pytest.raises(EstimatorError, match="window"):
        SavitzkyGolay(s, window=2, order=2)
    with pytest.raises(EstimatorError, match="unknown estimator 'ekf'"):
        build("iris-known-sensors", 0.01, estimator="ekf")
    with pytest.raises(EstimatorError, match="needs the sensors"):
        settings_for("kalman", None)
    with pytest.raises(EstimatorError, match="needs the sensors it reads"):
        fj.two_stage(iris.motion.system, iris.motion.reference, estimator="kalman")


def test_a_delay_the_estimator_was_not_told_about_is_refused() -> None:
    b = build("iris-known-sensors", 0.02, estimator="kalman")  # built for 1 tick of delay
    with pytest.raises(EstimatorError, match="delay of 1 ticks.*3 ticks"):
        fj.simulate(b.plant, b.controller, b.x0, 0.02, sensors=b.sensors.with_delay(3))
    with pytest.raises(EstimatorError, match="exact signals"):
        fj.simulate(b.plant, b.controller, b.x0, 0.02, sensors=None)


def test_the_filter_refuses_rigid_joints_and_another_arms_model() -> None:
    ur5 = build("ur5-rigid-wrist", 0.01).controller.motion.system
    with pytest.raises(EstimatorError, match="rigid.*savgol"):
        bind(KalmanFilter(iris_sensors()), ur5, 1e-3)
    assert bind(SavitzkyGolay(iris_sensors()), ur5, 1e-3) is not None  # model-free: fine
    iris = build("iris-known", 0.01).controller
    other = bind(SavitzkyGolay(iris_sensors()), ur5, 1e-3)
    with pytest.raises(EstimatorError, match="joints"):
        fj.controllers.TwoStageController(iris.motion, iris.torque, estimator=other)


def test_the_cli_picks_the_estimator_of_a_sensor_scenario(tmp_path, capsys) -> None:
    from flexjoint.cli import main

    out = tmp_path / "run.npz"
    argv = ["simulate", "--scenario", "iris-known-sensors", "--duration", "0.05", "--out", str(out)]
    assert main([*argv, "--estimator", "savgol"]) == 0
    log = fj.RunLog.load(out)
    assert log.metadata["estimator"]["kind"] == "savgol" and "est_dq" in log.extras
    assert main(["simulate", "--scenario", "iris-known", "--estimator", "kalman"]) == 2
    assert "needs the sensors it reads" in capsys.readouterr().err


def test_the_adaptive_scenario_estimates_its_models_error_in_the_acceleration() -> None:
    b = build("iris-adaptive-robust-sensors", 0.05)
    est = b.controller.estimator
    assert est.settings.acceleration_bias == 0.05 and est.size == 5
    log = b.simulate(progress=False)
    assert log.metadata["estimator"]["acceleration_bias"] == 0.05
    assert build("iris-known-sensors", 0.01).controller.estimator.size == 4


@pytest.mark.parametrize(
    ("estimator", "backend"), [("kalman", "auto"), ("kalman", "python"), ("savgol", "auto")]
)
def test_readings_of_another_arm_are_refused_by_name(estimator: str, backend: str) -> None:
    c = build("iris-known-sensors", 0.01, estimator=estimator, backend=backend).controller
    three = np.zeros(3)
    m = Measurement(0.0, three, three, three, three, np.zeros(1), np.zeros(1))
    with pytest.raises(EstimatorError, match=r"the reading q has shape \(3,\).* 2 entries"):
        c.step(m)
    two = np.zeros(2)
    m = Measurement(0.0, two, two, two, two, np.zeros(2), np.zeros(2))
    with pytest.raises(EstimatorError, match=r"the reading lam has shape \(2,\).* 1 entries"):
        c.step(m)
