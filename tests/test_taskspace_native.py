"""The kernel evaluates a task-space (Spline) reference itself, equal to Python to rounding.

The norm is tests/native_recipe.py's (per tick, relative max-norm errors <= 1e-12,
the backward differences with their rounding allowance), on the same replayed
measurements of Panda and UR5 on a table, for the known, robust and adaptive
two-stage controllers and the rigid baseline.
"""

from __future__ import annotations

import numpy as np
import pytest
from native_recipe import assert_close, case, measurements, pair, replay

import flexjoint as fj
from flexjoint.controllers.trajectories import Spline
from flexjoint.scenarios.table import frame_position
from flexjoint.taskspace import ForceProfile, LinePath, TaskSpaceReference, task_space_reference


def _reference(arm: str, force: object = 10.0):  # noqa: ANN202
    c = case(arm)
    frame = c.model().constraints[0].frame

    def reference(system: fj.ConstrainedRobot) -> TaskSpaceReference:
        p = frame_position(system.robot, frame, c.q0)
        # 0.1 s of motion inside the 0.12 s replay, then the held end
        path = LinePath(p, p + np.array([0.004, 0.003, 0.0]), duration=0.1)
        return task_space_reference(system, path, force, q_start=c.q0, rate=400.0)

    return reference


@pytest.mark.parametrize("arm", ["panda", "ur5"])
@pytest.mark.parametrize("spec", ["known", "known+robust", "adaptive+robust", "rigid-link"])
def test_native_spline_reference_equals_python(arm: str, spec: str) -> None:
    nat, py = pair(arm, spec, reference=_reference(arm))
    assert type(nat.motion.reference.trajectory) is Spline
    assert nat.motion.reference.trajectory.rest
    worst = replay(nat, py, measurements(arm))
    assert nat._native.reference_kind == "spline"
    assert_close(worst)


def test_native_spline_with_a_force_ramp_and_a_swap() -> None:
    """A ramp lambda_d (Python, each tick) with the native spline; a swapped-in reference."""
    ramp = ForceProfile.ramp(0.0, 10.0, 0.05)
    nat, py = pair("ur5", "known", reference=_reference("ur5", ramp))
    meas = measurements("ur5")
    assert_close(replay(nat, py, meas[:60]))
    assert nat._native.reference_kind == "spline"
    lam = [nat.motion.reference.force(m.t)[0] for m in meas[:60]]
    assert lam[0] == 0.0 and 0.0 < lam[30] < 10.0  # the ramp is what the kernel was given
    # a Polynomial reference swapped in mid-run goes back to the kernel's polynomial
    c = case("ur5")
    poly = fj.ConstrainedReference(nat.motion.system, c.trajectory, 10.0, q_guess=c.q0)
    nat.motion.reference = py.motion.reference = poly
    assert_close(replay(nat, py, meas[60:]))
    assert nat._native.reference_kind == "polynomial"


def test_spline_pieces_reproduce_evaluate() -> None:
    """Spline.pieces() (what set_spline is given) reproduce Spline.evaluate by the kernel's sum."""
    times = np.linspace(0.0, 0.5, 23)
    values = np.column_stack([np.sin(7 * times), np.cos(3 * times) ** 2])
    for rest in (False, True):
        spline = Spline(times, values, rest=rest)
        breaks, taylor = spline.pieces()
        assert taylor.shape == (len(breaks), spline.degree + 1, 2)
        assert spline.degree == (9 if rest else 5)
        # the pieces reproduce evaluate (the formula the kernel uses)
        for t in (0.013, 0.25, 0.4999):
            i = int(np.searchsorted(breaks, t, side="right")) - 1
            s = t - breaks[i]
            k = np.arange(spline.degree + 1)
            fact = np.array([float(np.prod(np.arange(1, j + 1))) for j in k])
            value = (s**k / fact) @ taylor[i]
            np.testing.assert_allclose(value, spline.evaluate(t)[0], rtol=1e-13, atol=1e-15)


def test_native_quintic_spline_equals_python() -> None:
    """A plain ConstrainedReference with a quintic (rest=False) Spline runs in the kernel too.

    The known-model step: on this wiggly reference (0.01 sin(20 t) on top) the
    robust specs' ``delta_u`` differs by 1.7e-11 relative (the q_d rounding of Eigen
    and numpy summing the Taylor terms in another order, ~3e-14 in tau_sd, times the
    robust term's rho / epsilon), above the recipe's 1e-12; the task-space
    references above pass it with the robust and adaptive specs.
    """
    c = case("ur5")
    times = np.linspace(0.0, 0.2, 41)
    q1 = c.trajectory.positions(times) + 0.01 * np.sin(20 * times)[:, None]

    def reference(system: fj.ConstrainedRobot) -> fj.ConstrainedReference:
        return fj.ConstrainedReference(system, Spline(times, q1), 10.0, q_guess=c.q0)

    nat, py = pair("ur5", "known", reference=reference)
    worst = replay(nat, py, measurements("ur5"))
    assert nat._native.reference_kind == "spline" and nat.motion.reference.trajectory.degree == 5
    assert_close(worst)
