"""The compiled controller step (``backend="native"``) equals the Python step.

The recipe, the replay and the norm are in ``native_recipe.py`` (its docstring
states the norm): per tick, ``||native - python||_inf / (||python||_inf + a_k)``
<= 1e-12, ``a_k`` the rounding bound of the backward differences.
"""

from __future__ import annotations

import numpy as np
import pytest
from native_recipe import (
    VARIANTS,
    _max,
    _rel,
    assert_close,
    case,
    compare,
    measurements,
    pair,
    replay,
)

import flexjoint as fj
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial, Spline
from flexjoint.controllers.two_stage import TwoStageController


@pytest.mark.parametrize("spec", ["known+single", "rigid-rotor", "adaptive-base+robust"])
@pytest.mark.parametrize("name", ["panda-line", "ur5-free"])
def test_two_constraint_rows_and_none(name: str, spec: str) -> None:
    """kappa = 2 (a 2 x 2 dPsi/dq^2) and kappa = 0 (aba for the q'' estimate)."""
    nat, py = pair(name, spec)
    assert case(name).kappa == (2 if name == "panda-line" else 0)
    assert_close(replay(nat, py, measurements(name)))


@pytest.mark.parametrize("spec", list(VARIANTS))
@pytest.mark.parametrize("name", ["iris", "ur5", "panda"])
def test_native_step_equals_python_step(name: str, spec: str) -> None:
    nat, py = pair(name, spec)
    meas = measurements(name)
    first = replay(nat, py, meas)
    assert_close(first)
    # every signal was compared; tau_sd' and tau_sd'' moved (the test is not vacuous)
    if isinstance(py, TwoStageController):
        assert {"tau_sd", "z", "tau_sd_dot", "tau_sd_ddot", "u | native tau_sd"} <= set(first)
    # reset() restarts both (state, differences, model); a second replay repeats the first
    nat.reset()
    py.reset()
    assert np.all(nat.state.z == 0) and nat.state.z.shape == py.state.z.shape
    assert not nat.state.has_differences and not py.state.has_differences
    if nat.state.P_hat is not None:
        assert py.state.P_hat is not None
        assert np.array_equal(nat.state.P_hat, py.state.P_hat)
    outs = [nat.step(m) for m in meas[:20]]
    nat.reset()
    again = [nat.step(m) for m in meas[:20]]
    for a, b in zip(outs, again, strict=True):
        assert np.array_equal(a.u, b.u) and np.array_equal(a.tau_sd, b.tau_sd)
    nat.reset()
    assert replay(nat, py, meas) == first


def test_python_evaluated_references() -> None:
    """A Spline (now in the kernel), a Polynomial subclass and a lam_d trajectory (Python)."""
    c = case("iris")

    class Shifted(Polynomial):
        pass

    times = np.linspace(0.0, 0.3, 12)
    q1 = np.array([c.trajectory.evaluate(t)[0] + 0.02 * np.sin(9 * t) for t in times])
    trajectories = [
        Spline(times, q1),
        Shifted(c.trajectory.start, c.trajectory.goal, 0.5),
    ]
    for traj in trajectories:
        lam = Polynomial([10.0], [12.0], 0.08)

        def reference(s: fj.ConstrainedRobot) -> ConstrainedReference:
            return ConstrainedReference(s, traj, lam, q_guess=c.q0)  # noqa: B023

        for spec in ("known", "adaptive+single", "rigid-link"):
            nat, py = pair("iris", spec, reference=reference)
            assert_close(replay(nat, py, measurements("iris")))
            assert nat._native.reference_kind != "polynomial"
    # a reference swapped in during a run is picked up (polynomial -> spline -> polynomial)
    nat, py = pair("iris", "known")
    meas = measurements("iris")
    assert_close(replay(nat, py, meas[:40]))
    swapped = ConstrainedReference(nat.motion.system, trajectories[0], 10.0, q_guess=c.q0)
    original = nat.motion.reference
    nat.motion.reference = py.motion.reference = swapped
    assert_close(replay(nat, py, meas[40:80]))
    nat.motion.reference = py.motion.reference = original
    assert_close(replay(nat, py, meas[80:]))


@pytest.mark.parametrize("spec", ["known", "adaptive-base+robust", "rigid-rotor"])
def test_alternating_python_and_native_steps(spec: str) -> None:
    """One controller, its ticks alternating between the backends, equals a pure Python run.

    Each tick takes the state the previous one returned (z, P_hat, the differencing
    memory), whichever backend made it: nothing is handed over by hand.
    """
    nat, py = pair("panda", spec)
    meas = measurements("panda")
    state = nat.state
    worst: dict[str, float] = {}
    taus: list[float] = []
    python_ticks = 0
    for k, m in enumerate(meas):
        if k % 7 in (3, 4):  # two Python ticks of the native controller
            a, state = nat._step_python(m, state)
            python_ticks += 1
        else:
            a, state = nat.tick(m, state)
        b = py.step(m)
        taus.append(_max(b.tau_sd))
        errors = compare(a, b, max(taus[-3:]), nat.period)
        errors["z (after)"] = _rel(state.z, py.state.z)
        if py.state.P_hat is not None:
            assert state.P_hat is not None
            errors["P_hat (after)"] = _rel(state.P_hat, py.state.P_hat)
        if py.state.tau_sd_prev is not None:
            assert state.tau_sd_prev is not None and state.tau_sd_dot_prev is not None
            errors["tau_sd (kept)"] = _rel(state.tau_sd_prev, py.state.tau_sd_prev)
            assert py.state.tau_sd_dot_prev is not None
            T = nat.period
            errors["tau_sd' (kept)"] = _rel(
                state.tau_sd_dot_prev, py.state.tau_sd_dot_prev, 2 * max(taus[-3:]) / T
            )
        for key, v in errors.items():
            worst[key] = max(worst.get(key, 0.0), v)
    assert python_ticks > 10 and nat.native
    assert {"tau_sd", "z", "z (after)"} <= set(worst)
    assert_close(worst)
    # tick() left the controller's own state alone: it is still the initial one
    assert not nat.state.has_differences and np.all(nat.state.z == 0)
