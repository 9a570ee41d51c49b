"""The sensor models (flexjoint.sensors, Python reference): statistics, quantisation, delay,
filters against their exact discretisation, derivatives, bad input, and the closed loop.

The expected values come from the settings and closed-form formulas written here
(the quantisation step 2 pi / (counts gamma), the step response of a first-order
low-pass at the ticks 1 - exp(-2 pi f_c t), scipy's zero-order-hold discretisation),
never from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal, stats

from flexjoint.loop.runlog import RunLog
from flexjoint.scenarios import build
from flexjoint.scenarios.errors import ScenarioError
from flexjoint.sensors import (
    LOGGED,
    Channel,
    Difference,
    PythonPipeline,
    Sensors,
    lanes,
    normals,
)
from flexjoint.sensors.errors import SensorError

T = 1e-3  # control period [s]


def run(sensors: Sensors, z: np.ndarray, n: int = 2, kappa: int = 1) -> np.ndarray:
    """Readings (K, L) of the Python pipeline for the truth rows ``z`` (K, L)."""
    p = PythonPipeline(lanes(sensors, n, kappa, T))
    return np.array([p.step(k, row) for k, row in enumerate(z)])


def lane_of(sensors: Sensors, name: str, n: int = 2, kappa: int = 1) -> slice:
    return slice(*lanes(sensors, n, kappa, T).offsets()[name])


# ------------------------------------------------------------------ statistics
def test_noise_and_bias_statistics_match_the_settings() -> None:
    sigma, bias = (0.01, 0.03), (0.2, -0.1)
    s = Sensors(tau_s=Channel(noise=sigma, bias=bias), lam=Channel(noise=0.5), seed=7)
    K = 20000
    z = np.tile(np.linspace(0.5, 3.0, 14), (K, 1))
    e = run(s, z) - z
    tau, lam = lane_of(s, "tau_s"), lane_of(s, "lam")
    for j, (sd, b) in enumerate(zip(sigma, bias, strict=True)):
        err = e[:, tau][:, j]
        assert abs(err.mean() - b) < 5 * sd / math.sqrt(K)  # 5 standard errors
        assert abs(err.std(ddof=1) / sd - 1) < 5 / math.sqrt(2 * K)
        assert stats.kstest((err - b) / sd, "norm").pvalue > 1e-3
    assert abs(e[:, lam].std(ddof=1) / 0.5 - 1) < 5 / math.sqrt(2 * K)
    # lanes and ticks are independent: the two torque lanes, and tick k against k + 1
    a, c = e[:, tau][:, 0], e[:, tau][:, 1]
    assert abs(np.corrcoef(a, c)[0, 1]) < 5 / math.sqrt(K)
    assert abs(np.corrcoef(a[:-1], a[1:])[0, 1]) < 5 / math.sqrt(K)
    # every other lane is untouched
    others = np.ones(14, bool)
    others[tau], others[lam] = False, False
    np.testing.assert_array_equal(e[:, others], 0.0)


def test_the_generator_is_a_function_of_seed_tick_and_lane() -> None:
    lanes_ = np.arange(5)
    np.testing.assert_array_equal(normals(3, 10, lanes_), normals(3, 10, lanes_))
    np.testing.assert_array_equal(normals(3, 10, lanes_)[2:], normals(3, 10, np.arange(2, 5)))
    assert not np.any(normals(3, 10, lanes_) == normals(4, 10, lanes_))
    assert not np.any(normals(3, 10, lanes_) == normals(3, 11, lanes_))
    big = normals(2**64 - 1, 2**40, np.arange(3))
    assert np.isfinite(big).all()


# ------------------------------------------------------------------ quantisation
def test_encoder_quantisation_step_is_exact() -> None:
    gear = (100.0, 50.0)
    s = Sensors(q=Channel(counts=2**17), qm=Channel(counts=2**17, gear_ratio=gear))
    ramp = np.linspace(-1.0, 1.0, 4001)
    z = np.zeros((ramp.size, 14))
    z[:, 0], z[:, 1] = ramp, 0.3 * ramp
    z[:, 10], z[:, 11] = 1e-4 * ramp, -1e-4 * ramp  # finer than the motor steps
    y = run(s, z)
    for lane, step in ((0, 2 * np.pi / 2**17), (1, 2 * np.pi / 2**17)):
        # whole counts of the step, bit for bit (round half to even)
        np.testing.assert_array_equal(y[:, lane], step * np.round(z[:, lane] / step))
        assert np.abs(y[:, lane] - z[:, lane]).max() <= step / 2 * (1 + 1e-12)
    for lane, g in ((10, gear[0]), (11, gear[1])):
        step = 2 * np.pi / (2**17 * g)  # a motor encoder behind the gear, link side
        np.testing.assert_array_equal(y[:, lane], step * np.round(z[:, lane] / step))
        levels = np.unique(y[:, lane])
        np.testing.assert_allclose(np.diff(levels).min(), step, rtol=1e-9)
        assert np.abs(y[:, lane] - z[:, lane]).max() <= step / 2 * (1 + 1e-12)
    np.testing.assert_array_equal(y[:, 2:10], 0.0)


def test_adc_step_quantises_to_multiples() -> None:
    s = Sensors(tau_s=Channel(step=0.005))
    z = np.zeros((500, 14))
    z[:, 4] = np.linspace(-0.7, 0.7, 500)
    y = run(s, z)[:, 4]
    np.testing.assert_array_equal(y, 0.005 * np.rint(z[:, 4] / 0.005))
    err = y - z[:, 4]
    assert np.abs(err).max() <= 0.0025 + 1e-15
    assert abs(err.std() - 0.005 / math.sqrt(12)) < 0.1 * 0.005 / math.sqrt(12)


# ------------------------------------------------------------------ delay
@pytest.mark.parametrize("ticks", [0, 1, 3, 5])
def test_the_delay_is_exact(ticks: int) -> None:
    s = Sensors(tau_s=Channel(delay=ticks), lam=Channel(delay=2))
    rng = np.random.default_rng(1)
    z = rng.normal(size=(60, 14))
    y = run(s, z)
    for k in range(60):
        np.testing.assert_array_equal(y[k, 4:6], z[max(k - ticks, 0), 4:6])
        assert y[k, 8] == z[max(k - 2, 0), 8]
        np.testing.assert_array_equal(y[k, :4], z[k, :4])  # undelayed lanes


# ------------------------------------------------------------------ filters
def test_bandwidth_filter_is_the_exact_discretisation() -> None:
    fc = 40.0
    w = 2 * np.pi * fc
    s = Sensors(tau_s=Channel(bandwidth=fc))
    # step response at the ticks: the continuous filter's, 1 - exp(-w t), input held on (t-T, t]
    z = np.zeros((200, 14))
    z[1:, 4] = 1.0
    y = run(s, z)[:, 4]
    t = np.arange(200) * T
    np.testing.assert_allclose(y, np.where(t > 0, 1 - np.exp(-w * t), 0.0), rtol=0, atol=1e-14)
    # any input: scipy's zero-order-hold discretisation of w / (s + w), one tick ahead
    u = np.random.default_rng(2).normal(size=300)
    z = np.zeros((300, 14))
    z[:, 5] = u
    y = run(s, z)[:, 5]
    A, B, _, _, _ = signal.cont2discrete(
        (np.array([[-w]]), np.array([[w]]), np.eye(1), np.zeros((1, 1))), T, method="zoh"
    )
    x, ref = u[0], [u[0]]  # the sensor starts settled on its first input
    for k in range(1, 300):
        x = A[0, 0] * x + B[0, 0] * u[k]  # input u_k held over (t_k - T, t_k]
        ref.append(x)
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-12)


def test_differenced_rates_and_their_filter() -> None:
    fc, slope = 100.0, 2.5
    s = Sensors(dq=Difference(fc), dtau_s=Difference())
    z = np.zeros((100, 14))
    t = np.arange(100) * T
    z[:, 0] = slope * t + 0.3
    z[:, 4] = np.sin(20 * t)
    z[:, 2] = 99.0  # the true rates are not used
    y = run(s, z)
    b = math.exp(-2 * math.pi * fc * T)
    k = np.arange(100)
    np.testing.assert_allclose(y[:, 2], np.where(k > 0, slope * (1 - b**k), 0.0), atol=1e-9)
    bd = np.r_[0.0, np.diff(z[:, 4]) / T]
    np.testing.assert_allclose(y[:, 6], bd, rtol=0, atol=1e-9)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: Channel(noise=-0.1), "-0.1"),
        (lambda: Channel(noise=(0.1, -2.0)), "-2.0"),
        (lambda: Channel(counts=0), "0 counts"),
        (lambda: Channel(counts=-5), "-5"),
        (lambda: Channel(counts=1.5), "1.5"),
        (lambda: Channel(delay=-1), "-1"),
        (lambda: Channel(delay=1.5), "1.5"),
        (lambda: Channel(bandwidth=0.0), "0.0"),
        (lambda: Channel(bandwidth=-3.0), "-3.0"),
        (lambda: Difference(cutoff=0), "0"),
        (lambda: Channel(gear_ratio=0.0), "0.0"),
        (lambda: Channel(counts=100, step=0.1), "not both"),
        (lambda: Channel(noise=float("nan")), "nan"),
        (lambda: Sensors(seed=-1), "-1"),
        (lambda: Sensors(tau_s=Difference()), "tau_s"),
    ],
)
def test_bad_settings_are_refused_naming_the_value(make, words: str) -> None:
    with pytest.raises(SensorError) as info:
        make()
    assert words in str(info.value)


def test_per_element_settings_must_fit_the_signal() -> None:
    with pytest.raises(SensorError, match=r"3 values .* 2 elements"):
        lanes(Sensors(tau_s=Channel(noise=(0.1, 0.2, 0.3))), 2, 1, T)


def test_simulate_refuses_what_is_not_sensors() -> None:
    b = build("iris-known", 0.01, backend="python")
    with pytest.raises(SensorError, match="Sensors"):
        b.simulate(sensors={"tau_s": 0.01})


# ------------------------------------------------------------------ the closed loop
def test_a_zero_setting_is_the_ideal_run(backend: str, tmp_path) -> None:
    ideal = build("iris-known", 0.3, backend=backend).simulate()
    zero = build("iris-known", 0.3, backend=backend).simulate(sensors=Sensors())
    assert zero.metadata["sensors"]["backend"] == backend
    assert "sensors" not in ideal.metadata and "meas_q" not in ideal.signals
    for name, arr in ideal.signals.items():
        np.testing.assert_array_equal(zero.signals[name], arr, err_msg=name)
    np.testing.assert_array_equal(zero.meas_q, ideal.q)
    np.testing.assert_array_equal(zero.meas_tau_s, ideal.tau_s)
    np.testing.assert_array_equal(zero.meas_lam, ideal.lam)
    loaded = RunLog.load(zero.save(tmp_path / "zero.npz"))
    assert set(LOGGED) <= set(loaded.signals)
    assert loaded.metadata["sensors"]["tau_s"] == Channel().to_dict()


def test_the_log_keeps_truth_and_readings_and_the_settings(tmp_path) -> None:
    s = Sensors(
        q=Channel(counts=4096),
        tau_s=Channel(noise=0.01, delay=1),
        lam=Channel(noise=0.05),
        dq=Difference(100.0),
        seed=3,
    )
    log = build("iris-known", 0.2, backend="python").simulate(sensors=s)
    step = 2 * np.pi / 4096
    np.testing.assert_array_equal(log.meas_q, step * np.round(log.q / step))
    err = log.meas_tau_s[1:] - log.tau_s[:-1]  # one tick late, plus the noise
    assert 0.007 < err.std() < 0.013
    assert log.metadata["sensors"]["seed"] == 3
    assert log.metadata["sensors"]["dq"] == {"kind": "difference", "cutoff": 100.0}
    again = build("iris-known", 0.2, backend="python").simulate(sensors=s)
    np.testing.assert_array_equal(again.meas_lam, log.meas_lam)  # seeded: the same run
    other = build("iris-known", 0.2, backend="python").simulate(sensors=Sensors(lam=s.lam, seed=4))
    assert not np.array_equal(other.meas_lam, log.meas_lam)
    loaded = RunLog.load(log.save(tmp_path / "noisy.npz"))
    np.testing.assert_array_equal(loaded.meas_dq, log.meas_dq)


def test_scaled_and_delayed_copies() -> None:
    s = Sensors(tau_s=Channel(noise=0.01, bias=0.1), dq=Difference(50.0))
    twice = s.scaled(2.0)
    assert twice.tau_s.noise == pytest.approx(0.02) and twice.tau_s.bias == pytest.approx(0.2)
    assert twice.dq == s.dq
    assert s.scaled(0.0).tau_s == Channel()
    late = s.with_delay(3)
    assert late.tau_s.delay == 3 and late.q.delay == 3 and late.dq == s.dq
    assert Sensors().ideal and not s.ideal


def test_sensor_scenarios_carry_their_sensors_and_reproduce_does_not_run_them() -> None:
    from flexjoint.scenarios import IRIS_SCENARIOS, SENSOR_SCENARIOS
    from flexjoint.scenarios.sensing import iris_sensors

    assert set(SENSOR_SCENARIOS) == {
        "iris-known-sensors",
        "iris-adaptive-robust-sensors",
        "panda-table-sensors",
    }
    assert not set(SENSOR_SCENARIOS) & set(IRIS_SCENARIOS)
    b = build("iris-known-sensors", 0.05, backend="python", seed=5)
    assert b.sensors == iris_sensors(seed=5)
    # IRIS's sidecar gear ratios, and the force noise in lambda's units [N/m]: F / (2 r)
    assert b.sensors.qm.gear_ratio == (100.0, 50.0)
    assert b.sensors.lam.noise == pytest.approx(0.06 / (2 * 0.3313305483867716))
    log = b.simulate()
    assert log.metadata["sensors"]["seed"] == 5 and "meas_lam" in log.signals
    with pytest.raises(ScenarioError, match="no sensors"):
        build("iris-known", 0.05, seed=1)


def test_the_cli_runs_a_sensor_scenario_and_logs_the_readings(tmp_path) -> None:
    from flexjoint.cli import main

    out = tmp_path / "run.npz"
    assert (
        main(
            ["simulate", "--scenario", "iris-known-sensors", "--duration", "0.1", "--out", str(out)]
        )
        == 0
    )
    log = RunLog.load(out)
    assert set(LOGGED) <= set(log.signals)
    assert log.metadata["scenario"] == "iris-known-sensors"
    assert log.metadata["sensors"]["q"]["counts"] == 2**17


def test_gear_ratios_from_the_sidecar_and_from_urdf_transmissions(tmp_path) -> None:
    from flexjoint.model.sources import data_path
    from flexjoint.sensors import sidecar_gear_ratios, urdf_gear_ratios

    # urdf/iris.drives.toml: gear_ratio = 100 (joint1) and 50 (joint2)
    assert sidecar_gear_ratios(data_path("iris.drives.toml"), ("joint1", "joint2")) == (100.0, 50.0)
    with pytest.raises(SensorError, match="'joint3'"):
        sidecar_gear_ratios(data_path("iris.drives.toml"), ("joint3",))
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="arm"><transmission name="t1"><joint name="j1"/><actuator name="m1">'
        "<mechanicalReduction>160</mechanicalReduction></actuator></transmission></robot>"
    )
    assert urdf_gear_ratios(urdf, ("j1",)) == (160.0,)
    with pytest.raises(SensorError, match=r"\['j2'\]"):
        urdf_gear_ratios(urdf, ("j1", "j2"))
