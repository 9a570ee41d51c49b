"""The compiled Kalman filter (cpp/include/flexjoint/kalman.hpp) equals the Python one.

The readings and torques of a short sensor run are replayed, tick by tick, through the
filter built with ``backend="native"`` and with ``backend="python"`` (the reference,
flexjoint/estimation/kalman.py). Per estimated signal and per entry of the filter's
vector, ``max |native - python| / (max |python| + 1e-300) <= 1e-10``: both integrate
the same model with the same gains, so only the order of floating-point operations
differs (measured: 6e-13 and below).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import require_native

import flexjoint as fj
from flexjoint.estimation import KalmanFilter
from flexjoint.estimation.kalman import KalmanEstimator
from flexjoint.plant.measurement import Measurement
from flexjoint.scenarios import build
from flexjoint.scenarios.sensing import iris_sensors

TOLERANCE = 1e-10


def reading(log: fj.RunLog, k: int, forces: bool = True) -> Measurement:
    """The controller's readings at tick ``k`` of ``log`` (without the force: kappa = 0)."""
    s = log.signals
    lam, dlam = (s["meas_lam"][k], s["meas_dlam"][k]) if forces else (np.zeros(0), np.zeros(0))
    rates = (s["meas_q"][k], s["meas_dq"][k], s["meas_tau_s"][k], s["meas_dtau_s"][k])
    return Measurement(float(s["t"][k]), *rates, lam, dlam)


def replay(est: KalmanEstimator, log: fj.RunLog) -> np.ndarray:
    """Per tick: the estimate (q, q', tau_s, tau_s', lambda, lambda') and the next x."""
    s = log.signals
    state, rows = est.initial(), []
    for k in range(len(log)):
        e, state = est.estimate(reading(log, k), state)
        state = est.sent(state, s["u"][k])
        rows.append(np.concatenate([e.q, e.dq, e.tau_s, e.dtau_s, e.lam, e.dlam, state.x]))
    return np.array(rows)


def assert_same(native: KalmanEstimator, log: fj.RunLog) -> None:
    python = KalmanEstimator(native.settings, native.system, native.period, backend="python")
    assert native.native and not python.native
    a, p = replay(native, log), replay(python, log)
    assert np.isfinite(p).all() and np.abs(p).max() > 0
    rel = np.abs(a - p).max(axis=0) / (np.abs(p).max(axis=0) + 1e-300)
    worst = int(np.argmax(rel))
    assert rel.max() <= TOLERANCE, f"column {worst} differs by {rel[worst]:.2e} (relative)"


@pytest.mark.parametrize(
    ("name", "duration"),
    [
        ("iris-known-sensors", 0.3),  # 4 states a joint, one constraint row, D = 1
        ("iris-adaptive-robust-sensors", 0.3),  # 5 states a joint (acceleration_bias)
        ("panda-table-sensors", 0.05),  # 7 joints with the URDF's link friction
    ],
)
def test_the_compiled_filter_is_the_python_filter(name: str, duration: float) -> None:
    require_native()
    b = build(name, duration)
    est = b.controller.estimator
    assert isinstance(est, KalmanEstimator) and est.native  # "auto" takes the compiled one
    assert_same(est, b.simulate(progress=False))


def test_the_compiled_filter_predicts_over_a_long_delay_like_the_python_one() -> None:
    require_native()
    sensors = iris_sensors().with_delay(4)
    b = build("iris-known-sensors", 0.1, estimator="none")
    controller = fj.two_stage(
        b.controller.motion.system,
        b.controller.motion.reference,
        b.metadata["gains"],
        derivatives="model-backward",
        estimator=KalmanFilter(sensors),
    )
    log = fj.simulate(b.plant, controller, b.x0, 0.1, sensors=sensors, progress=False)
    assert controller.estimator.delay == 4
    assert_same(controller.estimator, log)  # ticks 0..4 hold the first reading too


def test_a_free_arm_uses_aba_in_both() -> None:
    """kappa = 0: the model's q_l'' from ABA, no multiplier, no force lane read."""
    require_native()
    b = build("iris-known-sensors", 0.05)
    log = b.simulate(progress=False)
    free = fj.ConstrainedRobot(b.controller.motion.system.robot, [])
    sensors = iris_sensors()
    native = KalmanEstimator(KalmanFilter(sensors), free, 1e-3, backend="native")
    python = KalmanEstimator(KalmanFilter(sensors), free, 1e-3, backend="python")
    s = log.signals
    st_n, st_p = native.initial(), python.initial()
    for k in range(len(log)):
        m = reading(log, k, forces=False)
        (e_n, st_n), (e_p, st_p) = native.estimate(m, st_n), python.estimate(m, st_p)
        st_n, st_p = native.sent(st_n, s["u"][k]), python.sent(st_p, s["u"][k])
        for a, p in ((e_n.q, e_p.q), (e_n.dq, e_p.dq), (e_n.dtau_s, e_p.dtau_s), (st_n.x, st_p.x)):
            np.testing.assert_allclose(a, p, rtol=TOLERANCE, atol=1e-13)
        assert e_n.lam.shape == (0,)


def test_the_backend_is_chosen_like_the_controllers() -> None:
    b = build("iris-known-sensors", 0.01, backend="python")
    assert not b.controller.estimator.native  # backend="python": Python throughout
    with pytest.raises(fj.FlexJointError, match="unknown backend 'gpu'"):
        KalmanEstimator(
            KalmanFilter(iris_sensors()), b.controller.motion.system, 1e-3, backend="gpu"
        )
