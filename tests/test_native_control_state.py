"""The native controller step: state hand-over, errors, fallbacks, and a norm that bites."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from conftest import require_native
from native_recipe import TOL, _rel, assert_close, build, case, measurements, pair, replay

import flexjoint as fj
from flexjoint import native
from flexjoint.controllers.gains import MotionGains, TorqueGains
from flexjoint.controllers.motion import ConstrainedMotionStage, RigidMotionStage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.rigid import RigidBaselineController
from flexjoint.controllers.torque import JointTorqueStage
from flexjoint.controllers.two_stage import TwoStageController
from flexjoint.exceptions import FlexJointError
from flexjoint.scenarios import IRIS_Q0, IRIS_RADIUS
from flexjoint.system.errors import SingularConstraintError


def test_adaptive_inertias_are_a_cache_of_the_estimate_given() -> None:
    """The adaptive stage's Pinocchio inertias follow whichever P_hat it is handed."""
    nat, py = pair("ur5", "adaptive+robust")
    meas = measurements("ur5")
    assert_close(replay(nat, py, meas[:30]))
    motion = py.motion
    P_end, P_start = py.state.P_hat, motion.initial_parameters()
    assert P_end is not None and nat.state.P_hat is not None
    assert not np.allclose(P_end, P_start, rtol=1e-6)  # the estimate moved
    m = meas[30]
    a_end = motion.link_acceleration(m.q, m.dq, m.tau_s, P_end)
    a_start = motion.link_acceleration(m.q, m.dq, m.tau_s, P_start)
    assert np.array_equal(motion.link_acceleration(m.q, m.dq, m.tau_s, P_end), a_end)
    assert not np.allclose(a_end, a_start, rtol=1e-9)
    model = motion.robot.model  # left at the last estimate given (P_end)
    P = np.concatenate([model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)])
    assert _rel(P, motion.full_parameters(P_end)) < TOL
    # the q'' estimate equals that of a known-parameter stage on a robot with those inertias
    robot = motion.robot.with_inertial_parameters(motion.full_parameters(P_end))
    own = motion.system
    system = fj.ConstrainedRobot(robot, own.constraints, independent=own.independent.tolist())
    known = ConstrainedMotionStage(system, motion.reference, motion.gains)
    assert _rel(known.link_acceleration(m.q, m.dq, m.tau_s), a_end) < TOL
    nat.reset()
    assert nat.state.P_hat is not None and np.array_equal(nat.state.P_hat, P_start)


def test_singular_jacobian_raises_the_python_error() -> None:
    """Elbow straight on the circle: the same SingularConstraintError; no state changes."""
    nat, py = pair("iris", "adaptive+robust")
    meas = measurements("iris")
    assert_close(replay(nat, py, meas[:10]))
    m = meas[10]
    bad = dataclasses.replace(m, q=np.array([-np.pi / 2, 0.0]))
    messages = []
    for ctrl in (nat, py):
        with pytest.raises(SingularConstraintError) as err:
            ctrl.step(bad)
        messages.append(str(err.value))
    assert messages[0] == messages[1] and "singular" in messages[0]
    assert_close(replay(nat, py, meas[10:30]))


def _user_circle(robot: fj.FlexibleJointRobot) -> fj.ConstrainedRobot:
    r2 = IRIS_RADIUS**2
    user = fj.system.UserConstraint(
        "tool", fun=lambda X: [X @ X - r2], grad=lambda X: 2 * X[None, :], dimension=1
    )
    return fj.ConstrainedRobot(robot, user, q_ref=IRIS_Q0)


def test_user_constraint_falls_back_to_python() -> None:
    robot = fj.load_iris()
    system = _user_circle(robot)
    c = case("iris")
    ref = ConstrainedReference(system, c.trajectory, 10.0, q_guess=c.q0)
    g = c.gains
    mg = MotionGains.make(2, 1, g["K_lD"], g["Lambda_l"], g["k_I"])
    tg = TorqueGains.make(2, g["K_tD"], g["Lambda_t"])
    motion = ConstrainedMotionStage(system, ref, mg)
    auto = TwoStageController(motion, JointTorqueStage(robot, tg))
    assert not auto.native
    out = auto.step(measurements("iris")[0])
    assert np.all(np.isfinite(out.u))
    # with the kernels built the reason is the constraint (else that they are not built)
    why = "UserConstraint" if native.available() else "not built"
    with pytest.raises(native.NativeUnavailableError, match=why):
        TwoStageController(motion, JointTorqueStage(robot, tg), backend="native")
    rigid = RigidMotionStage(system, ref, mg)
    assert not RigidBaselineController(rigid).native
    with pytest.raises(native.NativeUnavailableError, match=why):
        RigidBaselineController(rigid, backend="native")


def test_unknown_backend_names_the_choices() -> None:
    nat_free = build("iris", "known", "python")
    assert isinstance(nat_free, TwoStageController)
    with pytest.raises(FlexJointError, match="'auto', 'native', 'python'"):
        TwoStageController(nat_free.motion, nat_free.torque, backend="fast")
    rigid = build("iris", "rigid-link", "python")
    with pytest.raises(FlexJointError, match="unknown backend 'C'"):
        RigidBaselineController(rigid.motion, backend="C")  # type: ignore[attr-defined]


def test_model_derivatives_run_compiled_but_not_in_the_native_loop_and_subclasses_stay_python() -> (
    None
):
    py = build("iris", "known", "python")
    assert isinstance(py, TwoStageController)
    require_native()
    model = TwoStageController(py.motion, py.torque, derivatives="model", backend="native")
    assert model.native  # tests/test_native_model_derivatives.py pins it to Python
    reason = model.native_loop_reason(2, 1)
    assert reason is not None and "derivatives='model' runs in the compiled step" in reason

    class Mine(JointTorqueStage):
        pass

    mine = TwoStageController(py.motion, Mine(py.torque.robot, py.torque.gains))
    assert not mine.native
    with pytest.raises(native.NativeUnavailableError, match="Mine"):
        TwoStageController(py.motion, Mine(py.torque.robot, py.torque.gains), backend="native")


# ------------------------------------------------- the norm is not vacuous
def _coriolis_sign(c: Any) -> None:
    f, robot = c.motion.feedforward, c.motion.robot
    c.motion.feedforward = lambda q, dq, w, dw, p=None: (
        f(q, dq, w, dw, p)[0] - 2 * robot.coriolis_matrix(q, dq) @ w,
        None,
        None,
        None,
    )


def _force_integral_sign(c: Any) -> None:
    f = c.motion.advance
    c.motion.advance = lambda state, T, lam, terms, rate=None: f(
        state, T, lam, terms, rate
    ).replace(z=state.z - T * (lam - terms.lam_d))


def _rotor_damping_sign(c: Any) -> None:
    c.motion.robot.rotor_damping = -c.motion.robot.rotor_damping


def _adaptation_sign(c: Any) -> None:
    f = c.motion.parameter_rate
    c.motion.parameter_rate = lambda t, terms: -f(t, terms)


def _torque_damping_sign(c: Any) -> None:
    f, K = c.torque._law, c.torque.gains.K_tD
    c.torque._law = lambda P, s, ddq, m: f(P, s, ddq, m) + 2 * K * s.r_t


def _robust_sign(c: Any) -> None:
    f = c.torque.delta_u
    c.torque.delta_u = lambda w: -f(w)


def _second_difference(c: Any) -> None:
    f = c._difference_derivatives

    def g(tau: np.ndarray, state: Any) -> tuple[np.ndarray, np.ndarray]:
        d1, d2 = f(tau, state)
        return d1, -d2

    c._difference_derivatives = g


def _link_acceleration_sign(c: Any) -> None:
    f = c.motion.link_acceleration
    c.motion.link_acceleration = lambda q, dq, tau, P=None, terms=None: -f(q, dq, tau, P, terms)


#: what is wrong -> (spec, mutation of the Python controller)
MUTATIONS: dict[str, tuple[str, Callable[[Any], None]]] = {
    "Coriolis term": ("known", _coriolis_sign),
    "force integral": ("known", _force_integral_sign),
    "rotor damping (rigid)": ("rigid-link", _rotor_damping_sign),
    "adaptation sign": ("adaptive+robust", _adaptation_sign),
    "K_tD r_t": ("known", _torque_damping_sign),
    "robust delta_u": ("known+robust", _robust_sign),
    "tau_sd'' sign": ("known", _second_difference),
    "q'' estimate": ("adaptive+single", _link_acceleration_sign),
}


@pytest.mark.parametrize("what", list(MUTATIONS))
def test_the_norm_catches_a_wrong_term(what: str) -> None:
    spec, mutate = MUTATIONS[what]
    nat, py = pair("iris", spec)
    mutate(py)
    worst = replay(nat, py, measurements("iris")[:60])
    assert max(worst.values()) > 1e3 * TOL, worst


def test_a_measurement_of_the_wrong_size_is_a_controller_error() -> None:
    from flexjoint import scenarios

    require_native()
    built = scenarios.build("iris-known", 1.0)
    m = built.plant.measure(0.0, built.x0, np.zeros(2))
    for bad in (dataclasses.replace(m, q=m.q[:1]), dataclasses.replace(m, lam=np.zeros(3))):
        with pytest.raises(fj.ControllerError, match="does not fit this controller.*(q|lam) must"):
            built.controller.step(bad)
