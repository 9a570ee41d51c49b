"""The whole-run native loop (flexjoint.loop.native_loop) against the Python loop of simulate.

Each case runs the same scenario twice, from fresh objects, with the compiled plant and
controller: once with ``loop="native"`` (every tick in flexjoint._native_kernels) and once
with ``loop="python"`` (simulate's Python loop calling the same kernels tick by tick).
Both compute the same operations on the same numbers, so the logs agree to rounding
(:data:`TOL`, relative to each signal's largest value); divergence stops at the same
tick with the same signal, message and partial log; Ctrl-C (a real SIGINT) keeps the
ticks done.
"""

from __future__ import annotations

import signal
from typing import Any

import numpy as np
import pytest
from conftest import require_native

import flexjoint as fj
from flexjoint.exceptions import DivergenceError, SimulationInterrupted
from flexjoint.loop.native_loop import CHECK_EVERY, loop_reason, run_module
from flexjoint.native.errors import NativeUnavailableError
from flexjoint.scenarios import SCENARIOS
from flexjoint.sensors import Sensors

TOL = 1e-12


@pytest.fixture(autouse=True)
def _native() -> None:
    require_native()
    if run_module() is None:
        pytest.fail("flexjoint._native_kernels is not built (pip install -e . with g++)")


def _built(name: str, duration: float, **options: Any) -> Any:
    return SCENARIOS[name].build(duration, backend="native", **options)


def _pair(name: str, duration: float, build: dict[str, Any] | None = None, **sim: Any):
    """(native-loop log, Python-loop log) of scenario ``name``; each from fresh objects."""
    logs = []
    for loop in ("native", "python"):
        b = _built(name, duration, **(build or {}))
        try:
            logs.append(b.simulate(loop=loop, progress=False, **sim))
        except DivergenceError as exc:
            logs.append(exc)
    return logs[0], logs[1]


def _same(a: fj.RunLog, b: fj.RunLog) -> None:
    """Same signals and extras (names, order, shapes; values to TOL), same metadata but loop."""
    assert list(a.signals) == list(b.signals)
    assert list(a.extras) == list(b.extras)
    for table_a, table_b in ((a.signals, b.signals), (a.extras, b.extras)):
        for name, va in table_a.items():
            vb = table_b[name]
            assert va.shape == vb.shape, name
            scale = max(1.0, float(np.max(np.abs(vb), initial=0.0)))
            err = float(np.max(np.abs(va - vb), initial=0.0)) / scale
            assert err <= TOL, (name, err)
    ma = {k: v for k, v in a.metadata.items() if k not in ("loop", "loop_reason")}
    mb = {k: v for k, v in b.metadata.items() if k not in ("loop", "loop_reason")}
    np.testing.assert_equal(ma, mb)
    assert a.metadata["loop"] == "native"
    assert b.metadata["loop"] == "python" and b.metadata["loop_reason"] == "loop='python'"


@pytest.mark.parametrize(
    ("name", "duration", "integrator"),
    [
        ("iris-known", 0.6, "rk4"),
        ("iris-adaptive-robust", 0.6, "rk4"),
        ("iris-adaptive-robust", 0.4, "dopri5"),
        ("iris-adaptive-robust", 0.3, "rk8"),
        ("iris-nonadaptive", 0.3, "rk4"),
        ("iris-rigid-rotor", 0.3, "rk4"),
        ("ur5-rigid-wrist", 0.2, "rk4"),
        ("panda-table", 0.15, "rk4"),
        ("panda-table-adaptive", 0.1, "rk4"),
    ],
)
def test_the_native_loop_reproduces_the_python_loop(
    name: str, duration: float, integrator: str
) -> None:
    native, python = _pair(name, duration, integrator=integrator)
    assert native.status == python.status == "completed"
    assert len(native) == round(duration / 1e-3) + 1
    _same(native, python)


def test_the_controller_state_after_the_run_is_the_python_loops() -> None:
    states = []
    for loop in ("native", "python"):
        b = _built("iris-adaptive-robust", 0.2)
        b.simulate(loop=loop, progress=False)
        states.append(b.controller.state)
    for field in ("z", "P_hat", "tau_sd_prev", "tau_sd_dot_prev"):
        a, b = getattr(states[0], field), getattr(states[1], field)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9 * np.max(np.abs(b)))


@pytest.mark.parametrize("raise_on_divergence", [True, False])
def test_divergence_stops_at_the_same_tick_with_the_same_partial_log(
    raise_on_divergence: bool,
) -> None:
    # |q'| rises from 0 to about 0.9 rad/s over the run: the bound stops it mid-way
    native, python = _pair(
        "iris-adaptive-robust",
        0.5,
        bounds={"dq": 0.5},
        raise_on_divergence=raise_on_divergence,
    )
    if raise_on_divergence:
        assert isinstance(native, DivergenceError) and isinstance(python, DivergenceError)
        assert str(native) == str(python)
        assert (native.time, native.signal) == (python.time, python.signal)
        native, python = native.log, python.log
    assert native.status == python.status == "diverged"
    assert 1 < len(native) < 501
    assert native.metadata["diverged_signal"] == "dq"
    _same(native, python)


def test_a_run_that_blows_up_diverges_alike_in_both_loops() -> None:
    # the single-bound robust law (30) with its amended bound blows up within a few ticks
    native, python = _pair("iris-adaptive-robust-single", 0.3)
    assert isinstance(native, DivergenceError) and isinstance(python, DivergenceError)
    assert str(native) == str(python) and native.signal == python.signal
    assert 0 < len(native.log) < 20
    _same(native.log, python.log)


def test_divergence_on_the_first_tick_logs_nothing_in_both_loops() -> None:
    native, python = _pair("iris-known", 0.05, bounds={"tau_s": 1e-9}, raise_on_divergence=False)
    assert len(native) == len(python) == 0
    _same(native, python)


def test_ctrl_c_keeps_the_ticks_done() -> None:
    b = _built("iris-adaptive-robust", 20.0)

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    try:
        with pytest.raises(SimulationInterrupted) as info:
            b.simulate(loop="native", progress=False)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    log = info.value.log
    done = len(log)
    assert log.status == "interrupted" and 0 < done < 20001
    assert done % CHECK_EVERY == 0  # signals are checked between blocks of ticks
    # the ticks kept are the Python loop's
    python = _built("iris-adaptive-robust", (done - 1) * 1e-3).simulate(
        loop="python", progress=False
    )
    assert len(python) == done
    keep = {k: v for k, v in log.metadata.items() if k not in ("status", "stopped_at", "message")}
    _same(fj.RunLog(log.signals, log.extras, keep), _relabel(python, keep))


def _relabel(log: fj.RunLog, meta: dict[str, Any]) -> fj.RunLog:
    """``log`` with the metadata ``meta`` but its own loop entries (durations differ)."""
    loop = {k: log.metadata[k] for k in ("loop", "loop_reason")}
    return fj.RunLog(log.signals, log.extras, {**meta, **loop})


def test_the_progress_bar_is_updated_from_the_native_loop(capsys: Any) -> None:
    b = _built("iris-known", 0.5)
    log = b.simulate(loop="native", progress=True)
    assert log.metadata["loop"] == "native"
    assert "0.50/0.50 s sim" in capsys.readouterr().err


def test_auto_picks_the_native_loop_and_records_why_not() -> None:
    b = _built("iris-known", 0.02)
    assert loop_reason(b.plant, b.controller) is None
    assert b.simulate(progress=False).metadata["loop"] == "native"
    seen: list[float] = []
    log = b.simulate(progress=False, on_tick=lambda t, x, out: seen.append(t))
    assert log.metadata["loop"] == "python" and "on_tick" in log.metadata["loop_reason"]
    assert len(seen) == 21
    log = b.simulate(progress=False, integrator="adaptive")
    assert log.metadata["loop"] == "python" and "'adaptive'" in log.metadata["loop_reason"]
    py = SCENARIOS["iris-known"].build(0.02, backend="python")
    log = py.simulate(progress=False)
    assert (
        log.metadata["loop"] == "python" and "plant runs in Python" in log.metadata["loop_reason"]
    )


def test_loop_native_refuses_what_it_does_not_cover_and_names_why() -> None:
    b = _built("iris-known", 0.02)
    with pytest.raises(NativeUnavailableError, match="on_tick"):
        b.simulate(loop="native", on_tick=lambda t, x, out: None)
    py = SCENARIOS["iris-known"].build(0.02, backend="python")
    with pytest.raises(NativeUnavailableError, match="plant runs in Python"):
        py.simulate(loop="native")
    with pytest.raises(fj.FlexJointError, match="unknown loop 'fast'"):
        b.simulate(loop="fast")


@pytest.mark.parametrize("robot", ["iris", "panda"])
def test_a_constant_torque_runs_in_the_native_loop_as_in_python(robot: str) -> None:
    # IRIS on its circle (kappa = 1), Panda free (kappa = 0, the articulated-body path)
    logs = []
    for loop in ("native", "python"):
        if robot == "iris":
            b = _built("iris-known", 0.3)
            plant, x0 = b.plant, b.x0
        else:
            panda = fj.load_example_robot("panda")
            plant = fj.Plant(fj.ConstrainedRobot(panda, []), backend="native")
            q0 = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.6])
            x0 = np.concatenate([q0, np.zeros(7), q0, np.zeros(7)])
        u = np.linspace(-0.5, 0.5, plant.n)
        ctrl = fj.ConstantTorque(u, kappa=plant.kappa)
        logs.append(fj.simulate(plant, ctrl, x0, 0.3, progress=False, loop=loop))
    assert logs[0].metadata["loop"] == "native"
    assert np.max(np.abs(logs[0].q - logs[0].q[0])) > 1e-3  # it moves
    _same(*logs)


def test_friction_and_a_torque_limit_run_in_the_native_loop_as_in_python() -> None:
    # link and motor friction in the plant and the controller's model, joint 1 saturating:
    # the native loop calls the plant's own (friction-aware, clipping) methods
    from test_friction import friction_closed_loop

    native, python = (friction_closed_loop("native", loop) for loop in ("native", "python"))
    assert python.metadata["saturation"]["ticks"][0] > 10  # the limit binds
    assert np.any(native.u_applied != native.u)
    _same(native, python)


@pytest.mark.parametrize(
    ("name", "duration"),
    [
        ("iris-known-sensors", 0.4),
        ("iris-adaptive-robust-sensors", 0.4),
        ("panda-table-sensors", 0.12),
    ],
)
def test_sensors_run_in_the_native_loop_as_in_python(name: str, duration: float) -> None:
    # the kernel runs its own copy of the compiled pipeline on the same truth (lambda'
    # included): the same readings reach the controller, the same meas_* are logged
    native, python = _pair(name, duration, {"estimator": "none"})  # the raw readings
    assert native.metadata["sensors"]["backend"] == "native"
    assert np.any(native.signals["meas_q"] != native.signals["q"])  # the sensors do act
    _same(native, python)
    for s in ("meas_q", "meas_dq", "meas_tau_s", "meas_lam", "meas_dlam"):
        assert s in native.signals, s


def test_sensors_under_a_constant_torque_keep_the_python_loop_and_say_so() -> None:
    b = _built("iris-known", 0.02)
    plant = b.plant
    log = fj.simulate(
        plant,
        fj.ConstantTorque(np.zeros(plant.n), plant.kappa),
        b.x0,
        0.02,
        progress=False,
        sensors=Sensors(),
    )
    assert log.metadata["loop"] == "python" and "sensors" in log.metadata["loop_reason"]


def test_a_controller_whose_step_is_replaced_on_the_object_keeps_the_python_loop() -> None:
    b = _built("iris-known", 0.02)
    seen: list[float] = []
    inner = b.controller.step

    def step(m: Any) -> Any:
        seen.append(m.t)
        return inner(m)

    b.controller.step = step
    log = b.simulate(progress=False)
    assert log.metadata["loop"] == "python"
    assert "TwoStageController.step is replaced" in log.metadata["loop_reason"]
    assert len(seen) == 21


def test_an_arm_with_rigid_joints_runs_in_the_native_loop_as_in_python() -> None:
    from flexjoint.scenarios.any_arm import arm_scenario

    # UR5 with a rigid wrist on its table, the force ramping up: the state has no rotor
    # for the wrist (2 n + 2 n_f), the log keeps the (4 n,) layout and the link torques
    wrist = "wrist_1_joint,wrist_2_joint,wrist_3_joint"
    logs = []
    for loop in ("native", "python"):
        built = arm_scenario("ur5", rigid=wrist, duration=0.2, backend="native")
        assert built.plant.layout.mixed
        logs.append(built.simulate(progress=False, loop=loop))
    _same(*logs)


def test_rigid_joints_with_friction_and_a_limit_run_in_the_native_loop_as_in_python() -> None:
    # joint 2 rigid: its link gets u - B_m q' less the motor friction at q', clipped
    from test_friction import friction_closed_loop

    native, python = (
        friction_closed_loop("native", loop, rigid=("joint2",)) for loop in ("native", "python")
    )
    assert native.metadata["loop"] == "native"
    assert python.metadata["saturation"]["ticks"][0] > 10  # the limit binds
    _same(native, python)


def test_a_force_trajectory_runs_in_the_native_loop_as_in_python() -> None:
    from flexjoint.scenarios.any_arm import FORCE_RAMP, arm_scenario

    # the arm scenarios ramp lambda_d up along a Polynomial: Python evaluates it at the
    # ticks before the run, the kernel reads each tick's value
    logs = []
    for loop in ("native", "python"):
        built = arm_scenario("ur5", duration=0.25, backend="native")
        logs.append(built.simulate(progress=False, loop=loop))
    native, python = logs
    assert 0.25 < FORCE_RAMP  # the run is inside the ramp: lambda_d moves at every tick
    assert np.all(np.diff(native.lam_des[:, 0]) > 0)
    _same(native, python)


def test_a_force_function_keeps_the_python_loop_and_says_so() -> None:
    from flexjoint.controllers.trajectories import Polynomial
    from flexjoint.scenarios.constants import IRIS_GAINS

    iris = fj.load_iris()
    q0 = np.array([-np.pi / 2, np.pi / 3])
    sphere = fj.Sphere("tool", (0, 0, 0), 0.3313305483867716)
    system = fj.ConstrainedRobot(iris, sphere, q_ref=q0)
    move = Polynomial(q0[:1], q0[:1] + 0.2, 0.5)
    reference = fj.ConstrainedReference(system, move, lambda t: 2.0 + t)
    ctrl = fj.two_stage(system, reference, IRIS_GAINS, backend="native")
    plant = fj.Plant(fj.ConstrainedRobot(iris, sphere, q_ref=q0), backend="native")
    assert "lambda_d is a Python function" in str(loop_reason(plant, ctrl))
    log = fj.simulate(plant, ctrl, plant.state(q0), 0.02, progress=False)
    assert log.metadata["loop"] == "python" and "lambda_d" in log.metadata["loop_reason"]
    assert log.lam_des[-1, 0] == pytest.approx(2.0 + 0.02)
