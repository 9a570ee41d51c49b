"""The recipe and the norm of tests/test_native_control*.py: native step against Python step.

Both backends are built by the same recipe and replay the same measurements,
recorded from a closed loop (:func:`flexjoint.benchmarking.timing.record`). The norm, per
tick k and signal x (``||.||`` the max norm over the entries), is

``e_k(x) = ||x_native - x_python|| / (||x_python|| + a_k(x))``, and every
``e_k <= 1e-12``,

with ``a_k = 0`` (plain relative error) for ``tau_sd``, ``lam_des``, ``z`` and
``P_hat`` (before and after the tick). The backward differences
``tau_sd' = (tau_sd,k - tau_sd,k-1) / T`` and ``tau_sd''`` turn a rounding
difference of ``tau_sd`` (1e-16 relative: Eigen and numpy sum products in a
different order) into ``1e-16 ||tau_sd|| / T`` and ``/ T^2``: for them
``a_k = 2 tau_bar / T`` and ``4 tau_bar / T^2`` with ``tau_bar`` the largest
``||tau_sd||`` of ticks k-2..k (the rounding bound of a difference quotient).
``u`` and ``delta_u`` take ``tau_sd''`` in with gains of order one (``I_ts``,
``rho / epsilon``), so end to end they differ by that amplified rounding (up to
about 1e-11 relative on IRIS); they are pinned with ``a_k = 0`` to the Python
torque stage evaluated on the native ``tau_sd, tau_sd', tau_sd''`` and the
Python ``q''`` estimate of the tick (and the native ``tau_sd'`` to the difference
of its own ``tau_sd``), except that ``delta_u``, which lies in ``[-rho, rho]``, takes
``a_k = max rho``: since the amended bounds (docs/scenario.md) put ``rho = 0`` on the
constant component of ``P_t``, ``||delta_u||`` can be far below its bound and a plain
relative error would measure rounding of near-zero entries. The arm cases replay
their fixed gains (``FIXED_ARM_GAINS``), with which this norm was set.
``test_the_norm_catches_a_wrong_term`` (in test_native_control_state.py) shows that
one wrong sign anywhere lifts these errors far above 1e-12. Without the compiled
kernels :func:`pair` skips the test (fails it under ``CI=true``,
``conftest.require_native``).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np
from conftest import require_native

import flexjoint as fj
from flexjoint.benchmarking.cases import ARMS, Case, arm_case, iris_case
from flexjoint.benchmarking.timing import record
from flexjoint.controllers.base import Controller, ControlOutput
from flexjoint.controllers.recipe import Adaptation, Robust, rigid_baseline, two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial
from flexjoint.controllers.two_stage import TwoStageController
from flexjoint.plant.measurement import RotorMeasurement
from flexjoint.scenarios.constants import FIXED_ARM_GAINS, REPLAY_ADAPTATION_GAIN
from flexjoint.scenarios.table import frame_position

TOL = 1e-12
TICKS = 120


# ----------------------------------------------------------------- recipe
def _other_case(name: str) -> Case:
    """Panda's tool on a line (kappa = 2), or a free UR5 (kappa = 0)."""
    arm = name.split("-")[0]
    frame, q = ARMS[arm]
    q0 = np.array(q)

    def load() -> fj.FlexibleJointRobot:
        return fj.load_example_robot(arm)

    if name == "panda-line":
        point = frame_position(load(), frame, q0)

        def system(r: fj.FlexibleJointRobot) -> fj.ConstrainedRobot:
            return fj.ConstrainedRobot(r, fj.Line(frame, point, (1.0, 0.0, 0.0)), q_ref=q0)
    else:

        def system(r: fj.FlexibleJointRobot) -> fj.ConstrainedRobot:
            return fj.ConstrainedRobot(r, [])

    wrong = {"link_factors": 1.2, "inertia": 1.3, "damping": 0.7, "stiffness": 1.3}
    return Case(
        name,
        load,
        system,
        q0,
        FIXED_ARM_GAINS,
        wrong,
        REPLAY_ADAPTATION_GAIN,
        lambda q1: Polynomial(q1, q1 + 0.1, 2.0),
    )


@functools.cache
def case(name: str) -> Case:
    if name in ("panda-line", "ur5-free"):
        return _other_case(name)
    # the fixed arm gains the norm was set with (designed gains change the recorded ticks)
    return iris_case() if name == "iris" else arm_case(name, FIXED_ARM_GAINS)


@functools.cache
def measurements(name: str) -> tuple[RotorMeasurement, ...]:
    return tuple(record(case(name), TICKS))  # type: ignore[arg-type]


#: name -> (motion, torque): motion known | rigid | adaptive | adaptive-base;
#: torque plain | per-parameter | single | link | rotor (the last two: rigid baseline).
VARIANTS: dict[str, tuple[str, str]] = {
    "known": ("known", "plain"),
    "known+robust": ("known", "per-parameter"),
    "known+single": ("known", "single"),
    "rigid-motion": ("rigid", "plain"),
    "rigid-link": ("rigid", "link"),
    "rigid-rotor": ("rigid", "rotor"),
    "adaptive+robust": ("adaptive", "per-parameter"),
    "adaptive-base+robust": ("adaptive-base", "per-parameter"),
    "adaptive+single": ("adaptive", "single"),
}


def build(
    name: str,
    spec: str,
    backend: str,
    reference: Callable[[fj.ConstrainedRobot], ConstrainedReference] | None = None,
    derivatives: str = "difference",
) -> Controller:
    """The controller ``spec`` for case ``name``, by the recipe (flexjoint.controllers.recipe).

    Its model is the case's own fresh copy (wrong for the adaptive specs), its
    reference the case's unless ``reference(system)`` is given; ``derivatives`` is the
    two-stage controller's.
    """
    c = case(name)
    motion_kind, torque_kind = VARIANTS[spec]
    adaptive = motion_kind.startswith("adaptive")
    system = c.model(wrong=adaptive)
    ref = c.reference if reference is None else reference
    if torque_kind in ("link", "rotor"):
        return rigid_baseline(system, ref, c.gains, feedback=torque_kind, backend=backend)
    base = motion_kind == "adaptive-base"
    return two_stage(
        system,
        ref,
        c.gains,
        adaptive=Adaptation(c.adaptation_gain, base=base, q_ref=c.q0 if base else None)
        if adaptive
        else None,
        robust=None if torque_kind == "plain" else Robust(torque_kind),
        rigid_model=motion_kind == "rigid",
        backend=backend,
        derivatives=derivatives,
    )


# ------------------------------------------------------------- comparison
def _max(x: np.ndarray) -> float:
    return float(np.max(np.abs(x), initial=0.0))


def _rel(a: np.ndarray, b: np.ndarray, extra: float = 0.0) -> float:
    """``||a - b|| / (||b|| + extra)`` (0 when both are zero)."""
    assert a.shape == b.shape
    err = _max(a - b)
    return 0.0 if err == 0.0 else err / (_max(b) + extra)


def compare(a: ControlOutput, b: ControlOutput, tau_bar: float, T: float) -> dict[str, float]:
    """The errors of one tick's outputs but u and delta_u (see the module docstring)."""
    assert type(a) is ControlOutput and a.q_des is None and b.q_des is None
    assert list(a.extras) == list(b.extras)
    amplified = {"tau_sd_dot": 2 * tau_bar / T, "tau_sd_ddot": 4 * tau_bar / T**2}
    errors = {
        "tau_sd": _rel(a.tau_sd, b.tau_sd),
        "lam_des": _rel(np.asarray(a.lam_des), np.asarray(b.lam_des)),
    }
    for key, x in b.extras.items():
        if key != "delta_u":
            errors[key] = _rel(a.extras[key], x, amplified.get(key, 0.0))
    return errors


def replay(nat: Any, py: Any, meas: Any) -> dict[str, float]:
    """Step both over ``meas``; the largest error of every signal (see the module docstring)."""
    assert nat.native and not py.native
    T = nat.period
    worst: dict[str, float] = {}
    taus: list[float] = []
    outs: list[tuple[ControlOutput, ControlOutput]] = []

    def note(errors: dict[str, float]) -> None:
        for key, value in errors.items():
            worst[key] = max(worst.get(key, 0.0), value)

    two_stage = isinstance(py, TwoStageController)
    for m in meas:
        if two_stage:  # the Python q'' estimate at this tick, before the Python step
            P = py.state.P_hat
            terms = py.motion.desired_torque(m.t, m.q, m.dq, py.state.z, P)
            ddq = py.motion.link_acceleration(m.q, m.dq, m.tau_s, P, terms)
        a, b = nat.step(m), py.step(m)
        outs.append((a, b))
        taus.append(_max(b.tau_sd))
        note(compare(a, b, max(taus[-3:]), T))
        note({"z (after)": _rel(nat.state.z, py.state.z)})
        if py.state.P_hat is not None:
            note({"P_hat (after)": _rel(nat.state.P_hat, py.state.P_hat)})
        if not two_stage:
            note({"u": _rel(a.u, b.u)})
            continue
        # u, delta_u: the Python torque stage on the native tau_sd, tau_sd', tau_sd''
        d1, d2 = a.extras["tau_sd_dot"], a.extras["tau_sd_ddot"]
        u, extras = py.torque.control(m, a.tau_sd, d1, d2, ddq)
        note({"u | native tau_sd": _rel(a.u, u)})
        if "delta_u" in extras:
            rho = _max(py.torque.rho)  # delta_u lies in [-rho, rho]: errors relative to that
            note({"delta_u | native tau_sd": _rel(a.extras["delta_u"], extras["delta_u"], rho)})
        if len(outs) > 1:  # the native differences are those of its own tau_sd
            note({"tau_sd_dot | native": _rel(d1, (a.tau_sd - outs[-2][0].tau_sd) / T)})
    return worst


def assert_close(worst: dict[str, float]) -> None:
    bad = {k: v for k, v in worst.items() if not v <= TOL}
    assert not bad, f"native differs from python: {bad} (all: {worst})"


def pair(name: str, spec: str, **kw: Any) -> tuple[Any, Any]:
    """The native and the Python controller ``spec`` for case ``name`` (needs the kernels)."""
    require_native()
    nat, py = build(name, spec, "native", **kw), build(name, spec, "python", **kw)
    assert nat.native and not py.native
    return nat, py
