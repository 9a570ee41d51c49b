"""The compiled sensor pipeline (flexjoint._native_sensors) against its Python reference.

Same settings and truth in, the same bits out: the counter-based generator, the
filters, quantisation, delay and differencing are the same floating-point
operations in the same order on both backends (docs/sensors.md). Without the
compiled module the tests skip (fail under ``CI=true``).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from flexjoint.native.loader import sensors_module
from flexjoint.scenarios import build
from flexjoint.scenarios.sensing import iris_sensors
from flexjoint.sensors import Channel, Difference, PythonPipeline, Sensors, lanes, normals, pipeline
from flexjoint.sensors.noise import splitmix

T = 1e-3


@pytest.fixture(scope="module")
def kernel():
    module = sensors_module()
    if module is None:
        reason = "flexjoint._native_sensors is not built"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    return module


def test_the_generator_gives_the_same_bits(kernel) -> None:
    for x in (0, 1, 12345, 2**63, 2**64 - 1):
        assert kernel.splitmix(x) == splitmix(x)
    for seed in (0, 7, 2**64 - 1):
        for tick in (0, 1, 999, 2**40):
            lanes_ = np.arange(40)
            ref = normals(seed, tick, lanes_)
            got = np.array([kernel.normal(seed, tick, int(j)) for j in lanes_])
            np.testing.assert_array_equal(got, ref)


SETTINGS = [
    Sensors(),
    Sensors(
        q=Channel(counts=2**12, bias=0.001, delay=2),
        dq=Difference(80.0),
        tau_s=Channel(noise=(0.01, 0.03), bias=0.2, bandwidth=150.0, delay=1),
        dtau_s=Channel(noise=0.5, delay=3),
        lam=Channel(noise=0.4, step=0.01, bandwidth=300.0),
        dlam=Difference(),
        qm=Channel(counts=2**17, gear_ratio=(100.0, 50.0), delay=5),
        dqm=Difference(100.0),
        seed=2**64 - 5,
    ),
    iris_sensors(seed=11),
]


@pytest.mark.parametrize("sensors", SETTINGS, ids=["ideal", "everything", "iris"])
def test_the_native_pipeline_is_the_python_one_bit_for_bit(kernel, sensors: Sensors) -> None:
    ln = lanes(sensors, 2, 1, T)
    py, cc = PythonPipeline(ln), pipeline(ln, "native")
    assert cc.backend == "native"
    rng = np.random.default_rng(5)
    z = np.cumsum(rng.normal(scale=0.01, size=(1500, ln.size)), axis=0)
    for _ in range(2):  # reset forgets the run
        for k, row in enumerate(z):
            np.testing.assert_array_equal(cc.step(k, row), py.step(k, row), err_msg=f"tick {k}")
        py.reset()
        cc.reset()


def test_the_native_pipeline_refuses_bad_input(kernel) -> None:
    cc = pipeline(lanes(Sensors(), 2, 1, T), "native")
    with pytest.raises(ValueError, match="14 float entries"):
        cc.step(0, np.zeros(3))
    with pytest.raises(ValueError, match="tick"):
        cc.step(-1, np.zeros(14))


def test_the_same_seed_gives_the_same_run_on_both_backends(kernel) -> None:
    from conftest import require_native

    require_native()
    logs = {
        b: build("iris-known", 0.5, backend=b).simulate(sensors=iris_sensors(seed=3))
        for b in ("python", "native")
    }
    assert logs["native"].metadata["sensors"]["backend"] == "native"
    assert logs["python"].metadata["sensors"]["backend"] == "python"
    py, cc = logs["python"], logs["native"]
    # the encoders read the same counts; the noisy signals agree to the plant's rounding
    np.testing.assert_array_equal(cc.meas_q, py.meas_q)
    np.testing.assert_array_equal(cc.meas_qm, py.meas_qm)
    for name in ("meas_tau_s", "meas_lam", "meas_dtau_s", "q", "tau_s", "lam"):
        scale = np.abs(py.signals[name]).max()
        np.testing.assert_allclose(cc.signals[name], py.signals[name], rtol=0, atol=1e-9 * scale)


def test_a_pipeline_carries_on_from_another_ones_state(kernel) -> None:
    # what the whole-run loop hands to Python at a tick it cannot compute
    ln = lanes(iris_sensors(seed=4), 2, 1, T)
    a, b = pipeline(ln, "native"), pipeline(ln, "native")
    rng = np.random.default_rng(9)
    z = np.cumsum(rng.normal(scale=0.01, size=(60, ln.size)), axis=0)
    for k in range(40):
        a.step(k, z[k])
    b._kernel.set_state(a._kernel.state())
    ya = [a.step(k, z[k]) for k in range(40, 60)]
    yb = [b.step(k, z[k]) for k in range(40, 60)]
    np.testing.assert_array_equal(np.array(ya), np.array(yb))
    fresh = pipeline(ln, "native")
    assert np.any(fresh.step(40, z[40]) != ya[0])  # the state does matter
    with pytest.raises(ValueError, match="does not fit"):
        b._kernel.set_state([0.0, 1.0])


def test_step_into_assembles_the_truth_as_step_does(kernel) -> None:
    ln = lanes(SETTINGS[1], 2, 1, T)
    a, b = pipeline(ln, "native"), pipeline(ln, "native")
    rng = np.random.default_rng(9)
    out = np.zeros((50, ln.size))
    for k in range(50):
        x, tau, dtau, lam, dlam = (rng.normal(size=m) for m in (8, 2, 2, 1, 1))
        b.step_into(k, x, tau, dtau, lam, dlam, out[k])
        z = np.concatenate((x[:4], tau, dtau, lam, dlam, x[4:]))
        np.testing.assert_array_equal(out[k], a.step(k, z))
    with pytest.raises(ValueError, match="lanes"):
        b.step_into(50, np.zeros(8), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(1), out[0])
