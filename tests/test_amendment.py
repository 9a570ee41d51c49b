"""The amendment of 2026-12-16 (docs/scenario.md): the constant of P_t is not uncertain.

``P_t = [I_ts, B_ts, I_m, B_m, 1]``: its last component multiplies ``tau_s`` in
``h_ts`` and is known exactly, so its robust bound is 0 and it is left out of the
single bound of law (30). The first version (0.5 on it too) stays as the ``-v1``
scenarios. An independent closed-form reference (docs/scenario.md) finds the
per-parameter law chattering with the first version (u1 jumping by about 7 N m
from tick to tick after convergence) and a largest tick-to-tick change of u1 after
2.5 s of about 3e-5 N m with the amendment.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SLOW_ON_PYTHON

import flexjoint as fj
from flexjoint.controllers.recipe import Robust
from flexjoint.controllers.torque import RobustTorqueStage, default_rho
from flexjoint.exceptions import ControllerError
from flexjoint.scenarios import SCENARIOS, build
from flexjoint.scenarios.constants import IRIS_GAINS
from flexjoint.scenarios.iris import iris_reference, iris_system

CHATTER_FROM = 2.5  # [s]: after the move has converged


def test_the_constant_gets_no_bound_and_leaves_the_single_bound() -> None:
    robot = fj.load_iris()
    r = robot
    # P_t written out from the drives (docs/notation.md), not by the code under test
    P = np.concatenate(
        [
            r.rotor_inertia / r.stiffness,
            r.rotor_damping / r.stiffness,
            r.rotor_inertia,
            r.rotor_damping,
            [1.0],
        ]
    )
    per = default_rho(P, "per-parameter")
    assert per[-1] == 0.0 and np.allclose(per[:-1], 0.5 * np.abs(P[:-1]), rtol=0, atol=0)
    single = default_rho(P, "single")
    assert single.shape == (1,) and single[0] == pytest.approx(0.5 * np.linalg.norm(P[:-1]))
    v1 = default_rho(P, "per-parameter", "v1")
    assert np.array_equal(v1, 0.5 * np.abs(P)) and v1[-1] == 0.5
    assert default_rho(P, "single", "v1")[0] == pytest.approx(0.5 * np.linalg.norm(P))
    stage = RobustTorqueStage(robot, fj.controllers.TorqueGains.make(2, 0.015, 20.0))
    assert np.array_equal(stage.rho, per)  # the stage's default is the amended bound
    with pytest.raises(ControllerError, match="unknown robust bounds 'v2'"):
        default_rho(P, "single", "v2")


def test_the_scenarios_use_the_amendment_and_keep_the_first_version() -> None:
    for name in ("iris-adaptive-robust", "iris-adaptive-robust-single"):
        assert f"{name}-v1" in SCENARIOS
        amended, first = build(name, 0.01), build(f"{name}-v1", 0.01)
        assert amended.metadata["robust_bounds"] == "amended"
        assert first.metadata["robust_bounds"] == "v1"
        rho, rho_v1 = amended.controller.torque.rho, first.controller.torque.rho
        if name.endswith("single"):
            assert rho.shape == rho_v1.shape == (1,) and rho[0] < rho_v1[0]
        else:
            assert rho[-1] == 0.0 and rho_v1[-1] == 0.5
            assert np.array_equal(rho[:-1], rho_v1[:-1])


def test_both_backends_take_the_same_bounds() -> None:
    """The compiled torque law reads the rho vector the Python stage holds."""
    model = iris_system()
    c = fj.two_stage(model, iris_reference(model), IRIS_GAINS, robust=Robust())
    spec = c.torque.native_spec()
    assert spec is not None and spec.kind == "PER_PARAMETER"
    assert np.array_equal(spec.arrays["rho"], c.torque.rho) and spec.arrays["rho"][-1] == 0.0


def largest_u1_step(log: fj.RunLog, after: float) -> float:
    """Largest tick-to-tick change of u1 [N m] after ``after`` [s]."""
    late = log.t > after
    return float(np.abs(np.diff(log.u[late, 0])).max())


@SLOW_ON_PYTHON
@pytest.mark.xdist_group("iris-runs")  # its amended run is test_controllers.py's
def test_the_amendment_removes_the_chatter(backend: str, scenario_run) -> None:
    _, amended = scenario_run("iris-adaptive-robust", 5.0, backend)
    _, first = scenario_run("iris-adaptive-robust-v1", 5.0, backend)
    assert amended.status == first.status == "completed"
    assert largest_u1_step(first, CHATTER_FROM) > 3.0  # about 7 N m: chatter
    assert largest_u1_step(amended, CHATTER_FROM) < 1e-3  # about 4e-5 N m (reference: 3e-5)
    late = amended.t > 4.5
    assert np.abs(amended.q[late] - amended.q_des[late]).max() < 1e-9  # [rad]
