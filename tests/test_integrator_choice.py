"""The default integrator (``integrator="auto"``): its rule, its accuracy, its errors."""

from __future__ import annotations

import numpy as np
import pytest

from flexjoint.exceptions import SimulationError
from flexjoint.loop.options import SimulationOptions
from flexjoint.plant.integrator_choice import (
    ACCURACY,
    DECAY,
    MAX_EVALUATIONS,
    amplification,
    choose_integrator,
    fixed_steps_for,
)
from flexjoint.plant.integrators import rk4_step, rk8_step
from flexjoint.scenarios import SCENARIOS
from flexjoint.scenarios.any_arm import arm_scenario

T = 1e-3


class LinearPlant:
    """``x' = A x`` with given modes (a block per mode, real or a complex pair)."""

    def __init__(self, modes: list[complex]) -> None:
        blocks = []
        for lam in modes:
            a, b = lam.real, lam.imag
            blocks.append(np.array([[a, -b], [b, a]]) if b else np.array([[a]]))
        size = sum(len(b) for b in blocks)
        self.A = np.zeros((size, size))
        i = 0
        for b in blocks:
            self.A[i : i + len(b), i : i + len(b)] = b
            i += len(b)
        self.n = 1

    def derivative(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.A @ x


@pytest.mark.parametrize(("method", "step"), [("rk4", rk4_step), ("rk8", rk8_step)])
@pytest.mark.parametrize("z", [0.3 + 0.0j, -2.5 + 0.0j, -0.4 + 1.9j, 0.0 + 2.7j])
def test_amplification_is_one_step_of_the_method_on_a_linear_mode(method, step, z) -> None:
    # one step of the library's own integrator on x' = [[a, -b], [b, a]] x from (1, 0)
    # is (Re R(z), Im R(z)) with z = (a + i b) h: an independent check of the tableau's R
    h = 1e-3
    A = np.array([[z.real, -z.imag], [z.imag, z.real]]) / h
    x = step(lambda y: A @ y, np.array([1.0, 0.0]), h)
    R = amplification(method, np.array([z]))[0]
    assert abs(complex(x[0], x[1]) - R) < 1e-13


def test_rk4_amplification_is_its_taylor_polynomial() -> None:
    z = np.array([0.5j, -1.0 + 0.5j, -2.785 + 0j])
    poly = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
    assert np.allclose(amplification("rk4", z), poly, rtol=0, atol=1e-14)


@pytest.mark.parametrize(
    ("method", "frequency", "steps"),
    [("rk8", 1000.0, 1), ("rk8", 1600.0, 2), ("rk8", 4700.0, 4), ("rk4", 1000.0, 4)],
)
def test_a_lightly_damped_mode_takes_the_steps_of_the_accuracy_bound(
    method, frequency, steps
) -> None:
    modes = np.array([-1.0 + 1j * frequency, -1.0 - 1j * frequency])
    assert fixed_steps_for(method, modes, T) == steps
    assert frequency * T / steps <= ACCURACY[method] < frequency * T / max(steps - 1, 1e-9)


def test_a_stiff_damped_mode_takes_the_fewest_steps_that_damp_it() -> None:
    modes = np.array([-2.15e4 + 0j, -10.0 + 0j])  # xarm7's overdamped link
    s = fixed_steps_for("rk8", modes, T)
    assert s == 5  # rk8 at T/4 (|R| = 0.15) is 1.1e-9 rad off on xarm7, at T/5 9.9e-11
    assert abs(amplification("rk8", np.array([-2.15e4 * T / s]))[0]) <= DECAY
    assert abs(amplification("rk8", np.array([-2.15e4 * T / (s - 1)]))[0]) > DECAY


def test_rk4_never_damps_a_stiff_real_mode_below_a_quarter() -> None:
    # why the rule does not choose rk4 (docs/integrators.md): min |R(z)| on z in [-2.785, 0]
    z = np.linspace(-2.785, 0.0, 2001) + 0j
    assert np.min(np.abs(amplification("rk4", z))) > 0.27 > DECAY


def test_the_choice_takes_the_fewest_rk8_steps_and_says_so() -> None:
    oscillating = choose_integrator(LinearPlant([3000j]), np.ones(2), T)
    assert (oscillating.method, oscillating.steps) == ("rk8", 2)
    assert oscillating.max_step == pytest.approx(T / 2)
    assert "rk8, 2 steps" in oscillating.reason and "3e+03 1/s" in oscillating.reason
    stiff = choose_integrator(LinearPlant([-2.15e4, 400j]), np.ones(3), T)
    assert (stiff.method, stiff.steps) == ("rk8", 5)
    assert stiff.fastest == pytest.approx(2.15e4, rel=1e-6)


def test_a_plant_beyond_the_fixed_steps_falls_back_to_dopri5() -> None:
    choice = choose_integrator(LinearPlant([2e6j]), np.ones(2), T)
    assert choice.method == "dopri5" and choice.steps == 0
    assert f"more than {MAX_EVALUATIONS} derivatives" in choice.reason


def test_a_plant_whose_jacobian_fails_falls_back_to_dopri5() -> None:
    class Broken(LinearPlant):
        def derivative(self, x, u):
            raise RuntimeError("no derivative here")

    choice = choose_integrator(Broken([1j]), np.ones(2), T)
    assert choice.method == "dopri5" and "no derivative here" in choice.reason


def _fine_error(built, log) -> float:
    fine = built.simulate(progress=False, integrator="rk4", max_step=built.controller.period / 80)
    return float(np.max(np.abs(log.q - fine.q)))


@pytest.mark.parametrize("arm", ["ur10", "xarm7"])
def test_auto_keeps_a_fast_and_a_stiff_arm_within_1e_9_rad(arm) -> None:
    # ur10: one rk8 step a tick is 6.8e-9 rad off (benchmarks/bench_integrators.py);
    # xarm7: an overdamped link at -2.15e4 1/s that rk4 at 2.5e-4 s cannot integrate
    built = arm_scenario(arm, backend="native")
    log = built.simulate(progress=False)
    chosen = log.metadata["integrator_choice"]
    assert log.metadata["integrator"] == chosen["method"] and log.metadata["status"] == "completed"
    if arm == "ur10":
        assert chosen["method"] == "rk8" and chosen["steps"] >= 2
    assert _fine_error(built, log) <= 1e-9


def test_auto_chooses_the_same_on_both_backends_and_the_runs_agree() -> None:
    logs = {}
    for backend in ("native", "python"):
        built = SCENARIOS["iris-adaptive-robust"].build(0.3, backend=backend)
        logs[backend] = built.simulate(progress=False, loop="python")
    a, b = (logs[k].metadata["integrator_choice"] for k in ("native", "python"))
    assert (a["method"], a["steps"]) == (b["method"], b["steps"])
    assert a["fastest_mode"] == pytest.approx(b["fastest_mode"], rel=1e-6)
    assert np.max(np.abs(logs["native"].q - logs["python"].q)) < 1e-10


def test_a_max_step_caps_the_auto_step() -> None:
    built = SCENARIOS["iris-known"].build(0.05, backend="native")
    log = built.simulate(progress=False, max_step=2.5e-4)
    assert log.metadata["integrator"] == "rk8" and log.metadata["max_step"] == 2.5e-4


def test_an_explicit_integrator_keeps_its_classic_step() -> None:
    built = SCENARIOS["iris-known"].build(0.05, backend="native")
    assert built.simulate(progress=False, integrator="rk4").metadata["max_step"] == 1e-4
    rk8 = built.simulate(progress=False, integrator="rk8").metadata
    assert rk8["max_step"] == built.controller.period and "integrator_choice" not in rk8


@pytest.mark.parametrize(
    ("settings", "match"),
    [
        ({"rtol": 0.0}, "rtol must be finite and > 0, got 0.0"),
        ({"atol": -1e-12}, "atol must be finite and > 0"),
        ({"rtol": float("nan")}, "rtol must be finite"),
        ({"rtol": "tight"}, "rtol must be a number"),
        ({"integrator": "euler"}, "unknown integrator 'euler'; use 'auto'"),
    ],
)
def test_bad_integrator_settings_are_refused_by_name(settings, match) -> None:
    with pytest.raises(SimulationError, match=match):
        SimulationOptions(**settings)


def test_a_fixed_step_longer_than_the_period_is_refused_with_the_fix() -> None:
    built = SCENARIOS["iris-known"].build(0.05, backend="native")
    with pytest.raises(SimulationError, match=r"longer than the control period.*max_step <= "):
        built.simulate(progress=False, integrator="rk8", max_step=2 * built.controller.period)


def test_dopri5_tolerances_reach_the_kernel() -> None:
    built = SCENARIOS["iris-adaptive-robust"].build(0.2, backend="native")
    loose = built.simulate(progress=False, integrator="dopri5", rtol=1e-3, atol=1e-3)
    tight = built.simulate(progress=False, integrator="dopri5", rtol=1e-11, atol=1e-13)
    fine = built.simulate(progress=False, integrator="rk4", max_step=built.controller.period / 40)
    assert loose.metadata["rtol"] == 1e-3 and tight.metadata["atol"] == 1e-13
    err = [float(np.max(np.abs(log.q - fine.q))) for log in (loose, tight)]
    assert err[1] < err[0] / 10
    # the Python loop hands the same tolerances to the plant: the same run
    python = built.simulate(
        progress=False, integrator="dopri5", rtol=1e-3, atol=1e-3, loop="python"
    )
    assert python.metadata["loop"] == "python"
    assert np.max(np.abs(python.q - loose.q)) < 1e-12
