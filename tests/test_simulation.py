"""The closed loop: ticks, zero-order hold, logging, divergence.

The tests with a plant run on both backends (the ``backend`` fixture); the run
log says which backend ran, and the tests check it.
"""

import numpy as np
import pytest
from conftest import IRIS_RADIUS, Q2_STAR

import flexjoint as fj
from flexjoint.controllers.base import Controller, ControlOutput
from flexjoint.plant.integrators import integrate_interval, rk4_step

Q_START = np.array([-np.pi / 2, Q2_STAR])


@pytest.fixture(scope="module")
def plant(backend):
    robot = fj.load_iris()
    system = fj.ConstrainedRobot(robot, fj.Sphere("tool", radius=IRIS_RADIUS), independent=[0])
    plant = fj.Plant(system, backend=backend)
    assert plant.backend == backend
    return plant


class Recorder(Controller):
    """Records what it is given; torque = tick index (to see the hold)."""

    period = 2e-3

    def __init__(self):
        self.seen = []
        self.resets = 0

    def reset(self):
        self.resets += 1
        self.seen = []

    def step(self, measurement):
        self.seen.append(measurement)
        u = np.full(2, 0.01 * len(self.seen))
        return ControlOutput(
            u, 2 * u, measurement.q + 1.0, np.array([3.0]), {"count": len(self.seen)}
        )


def test_log_of_a_run(plant, backend):
    x0 = plant.state(Q_START)
    ctrl = Recorder()
    ticks = []
    log = fj.simulate(
        plant,
        ctrl,
        x0,
        0.02,
        on_tick=lambda t, x, out: ticks.append(t),
        metadata={"scenario": "unit"},
    )
    assert ctrl.resets == 1
    assert len(log) == 11 == len(ctrl.seen) == len(ticks)
    np.testing.assert_allclose(log.t, np.arange(11) * 2e-3)
    np.testing.assert_allclose([m.t for m in ctrl.seen], log.t)
    np.testing.assert_array_equal(log.q[0], Q_START)
    np.testing.assert_allclose(log.tau_s, plant.robot.stiffness * (log.qm - log.q))
    np.testing.assert_allclose(log.u[:, 0], 0.01 * np.arange(1, 12))
    np.testing.assert_allclose(log.tau_sd, 2 * log.u)
    np.testing.assert_allclose(log.q_des, log.q + 1.0)
    np.testing.assert_allclose(log.lam_des, 3.0)
    np.testing.assert_array_equal(log.extras["count"], np.arange(1, 12))
    assert np.abs(log.psi).max() < 1e-10
    meta = log.metadata
    assert meta["status"] == "completed" and meta["scenario"] == "unit"
    assert meta["robot"] == {
        "kind": "iris",
        "location": "paper",
        "locked_joints": [],
        "package_dirs": [],
        "lock_configuration": [],
        "repair_inertia": False,
        "drives_origin": f"table:{fj.model.loading.data_path('iris.drives.toml')}",
        "drives_period": 0.001,
    }
    assert meta["drives"]["origin"] == meta["robot"]["drives_origin"]
    assert meta["drives"]["joints"]["joint2"]["K_s"] == 8.5  # paper, Table 1
    assert meta["drives"]["joints"]["joint2"]["gear_ratio"] == 50.0
    assert meta["inertia_repairs"] == []
    assert meta["control_period"] == 2e-3 and meta["controller"] == "Recorder"
    assert meta["plant_backend"] == backend and meta["controller_backend"] == "python"
    assert meta["joint_names"] == ["joint1", "joint2"]
    # the controller saw A1 only
    assert type(ctrl.seen[0]) is fj.plant.Measurement


def test_zero_order_hold(plant):
    # with u held over a tick, the logged state equals integrating the plant with that u
    x0 = plant.state(Q_START)
    ctrl = Recorder()
    log = fj.simulate(plant, ctrl, x0, 4e-3)
    x1 = integrate_interval(lambda y: plant.derivative(y, log.u[0]), x0, 2e-3)
    np.testing.assert_allclose(log.q[1], x1[:2], atol=1e-14)
    np.testing.assert_allclose(log.qm[1], x1[4:6], atol=1e-14)


def test_log_survives_a_save_and_rebuild(plant, tmp_path):
    log = fj.simulate(plant, fj.ConstantTorque(np.zeros(2), kappa=1), plant.state(Q_START), 0.01)
    back = fj.RunLog.load(log.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(back.q, log.q)
    robot = fj.model.load_robot(back.metadata["robot"])
    np.testing.assert_allclose(robot.rotor_inertia, plant.robot.rotor_inertia)


def test_adaptive_integrator_agrees_with_rk4(plant, backend):
    x0 = plant.state(Q_START, plant.system.L(Q_START) @ np.array([0.5]))
    ctrl = fj.ConstantTorque(np.array([0.2, -0.1]), kappa=1)
    rk4 = fj.simulate(plant, ctrl, x0, 0.05)
    dop = fj.simulate(plant, ctrl, x0, 0.05, integrator="adaptive")
    np.testing.assert_allclose(dop.q, rk4.q, atol=1e-9)
    np.testing.assert_allclose(dop.lam, rk4.lam, atol=1e-6)
    assert dop.metadata["integrator"] == "adaptive"
    assert dop.metadata["plant_backend"] == rk4.metadata["plant_backend"] == backend


def test_divergence_on_a_user_bound(plant):
    x0 = plant.state(Q_START)
    ctrl = fj.ConstantTorque(np.array([5.0, 0.0]), kappa=1)
    with pytest.raises(fj.DivergenceError) as info:
        fj.simulate(plant, ctrl, x0, 1.0, bounds={"dq": 0.5})
    err = info.value
    assert err.signal == "dq"
    assert 0.0 < err.time < 1.0
    msg = str(err)
    assert f"t = {err.time:.4f} s" in msg and "|dq|" in msg and "exceeds its bound 0.5" in msg
    log = err.log
    assert log.diverged and log.metadata["diverged_signal"] == "dq"
    assert log.metadata["diverged_at"] == pytest.approx(err.time)
    # rows up to (not including) the tick that broke the bound, all within it
    assert len(log) == round(err.time / 1e-3)
    assert np.abs(log.dq).max() <= 0.5
    np.testing.assert_allclose(log.t, np.arange(len(log)) * 1e-3)


def test_divergence_without_raising(plant):
    x0 = plant.state(Q_START)
    ctrl = fj.ConstantTorque(np.array([5.0, 0.0]), kappa=1)
    log = fj.simulate(plant, ctrl, x0, 1.0, bounds={"dq": 0.5}, raise_on_divergence=False)
    assert log.metadata["status"] == "diverged" and log.diverged
    assert 0 < len(log) < 1001
    assert "exceeds its bound" in log.metadata["message"]


def test_huge_torque_diverges(plant):
    x0 = plant.state(Q_START)
    ctrl = fj.ConstantTorque(np.array([1e6, -1e6]), kappa=1)
    with pytest.raises(fj.DivergenceError) as info:
        fj.simulate(plant, ctrl, x0, 1.0)
    err = info.value
    assert err.signal in ("dqm", "dq", "tau_s", "lam", "state")
    assert err.time < 0.1
    assert err.log is not None and len(err.log) == round(err.time / 1e-3)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"duration": 0.0}, "duration must be finite and > 0"),
        ({"duration": np.inf}, "duration must be finite"),
        ({"integrator": "euler"}, "unknown integrator 'euler'"),
        ({"max_step": -1.0}, "max_step must be finite and > 0"),
        ({"bounds": {"speed": 1.0}}, "cannot bound unknown signal 'speed'"),
    ],
)
def test_bad_settings(plant, kwargs, pattern):
    args = {"duration": 0.01, **kwargs}
    with pytest.raises(fj.SimulationError, match=pattern):
        fj.simulate(plant, fj.ConstantTorque(np.zeros(2), kappa=1), plant.state(Q_START), **args)


def test_bad_state_and_controller(plant):
    with pytest.raises(fj.SimulationError, match="shape \\(8,\\)"):
        fj.simulate(plant, fj.ConstantTorque(np.zeros(2), kappa=1), np.zeros(5), 0.01)
    with pytest.raises(fj.ControllerError, match="3 torques but the robot has 2 joints"):
        fj.simulate(plant, fj.ConstantTorque(np.zeros(3), kappa=1), plant.state(Q_START), 0.01)


def test_integrators_directly_without_a_plant():
    # x' = -x: RK4 and DOP853 against exp(-t)
    f = lambda x: -x  # noqa: E731
    x = integrate_interval(f, np.array([1.0]), 1.0, max_step=1e-2)
    assert x[0] == pytest.approx(np.exp(-1.0), rel=1e-9)
    x = integrate_interval(f, np.array([1.0]), 1.0, method="adaptive")
    assert x[0] == pytest.approx(np.exp(-1.0), rel=1e-8)
    assert rk4_step(f, np.array([1.0]), 0.1)[0] == pytest.approx(
        1 - 0.1 + 0.1**2 / 2 - 0.1**3 / 6 + 0.1**4 / 24, rel=1e-15
    )
    with pytest.raises(fj.SimulationError, match="unknown integrator 'leapfrog'"):
        integrate_interval(f, np.array([1.0]), 1.0, method="leapfrog")
