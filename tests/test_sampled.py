"""The sampled-data check (controllers.tuning.sampled and .loops).

As the period shrinks, the spectral radius of one period's map tends to
``exp(-alpha T)``, where ``alpha`` is the slowest decay rate of the continuous-time
closed loop. About a rest point with the model right, the paper's error equations
give that spectrum in closed form: (19) linearised at rest, ``A r_l' = -L^T K_lD L r_l``
(rates ``eig(A^-1 L^T K_lD L)``) with ``e_l' = -Lambda_l e_l + r_l``; (21),
``I_ts r_t' = -(B_ts + K_tD) r_t`` with ``e_t' = -Lambda_t e_t + r_t``; and the force
integral, ``e_f = -k_I z`` once ``r_l, e_t`` have gone (18). The rates below are
computed from those equations, not by the code under test.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexjoint.controllers.gains import Gains, check_gains
from flexjoint.controllers.recipe import two_stage
from flexjoint.controllers.tuning.loops import effective_inertia
from flexjoint.controllers.tuning.sampled import sampled_margin, tick_jacobian
from flexjoint.exceptions import ControllerError
from flexjoint.plant.plant import Plant
from flexjoint.scenarios import IRIS_GAINS
from flexjoint.scenarios.iris import iris_reference, iris_system

REST = 3.0  # [s]: the IRIS reference is at rest after 2 s


def continuous_rates(system, gains: Gains, q: np.ndarray) -> np.ndarray:
    """All decay rates [1/s] of the continuous closed loop at rest at q, from (18)-(21)."""
    r = system.robot
    L = system.L(q)
    A = L.T @ r.mass_matrix(q) @ L
    motion = np.linalg.eigvals(np.linalg.solve(A, L.T @ np.diag(gains.motion.K_lD) @ L)).real
    I_ts, B_ts = r.rotor_inertia / r.stiffness, r.rotor_damping / r.stiffness
    torque = (B_ts + gains.torque.K_tD) / I_ts
    return np.concatenate(
        [motion, gains.motion.Lambda_l, torque, gains.torque.Lambda_t, gains.motion.k_I]
    )


@pytest.mark.parametrize("k_I", [10.0, 30.0])  # slowest: the force loop, then the motion loop
def test_sampled_radius_tends_to_the_continuous_margin(k_I: float) -> None:
    model = iris_system()
    mapping = {**IRIS_GAINS, "k_I": k_I}
    gains = Gains.from_mapping(mapping, 2, 1)
    q = iris_reference(model).full_configuration(REST)
    alpha = float(np.min(continuous_rates(model, gains, q)))
    errors = []
    for T in (1e-3, 2.5e-4, 1e-4):
        c = two_stage(model, iris_reference(model), mapping, period=T)
        rate = sampled_margin(c, times=[REST]).rate(T)
        errors.append(abs(rate - alpha) / alpha)
    assert errors[-1] < 3e-3  # within 0.3 % of the continuous-time margin at T = 0.1 ms
    assert errors[0] > errors[1] > errors[2]  # and closer as the period shrinks


def test_iris_paper_gains_pass_both_margins() -> None:
    model = iris_system()
    c = two_stage(model, iris_reference(model), IRIS_GAINS)
    check = c.gain_check
    assert check.lemma_ok and check.sampled_ok and check.ok
    assert check.sampled is not None and np.all(check.sampled < 1.0)
    assert "sampled loop at T = 0.001 s stable" in str(check)
    margin = sampled_margin(c, times=[0.0, 1.0, REST])
    assert margin.stable and margin.radius < 0.995


def test_the_tick_jacobian_has_one_row_per_state() -> None:
    model = iris_system()
    c = two_stage(model, iris_reference(model), IRIS_GAINS)
    J = tick_jacobian(c, Plant(model), REST)
    n, kappa = 2, 1
    assert J.shape == (7 * n - kappa, 7 * n - kappa) and np.all(np.isfinite(J))


def test_joint_that_does_not_move_gets_infinite_inertia() -> None:
    """On its circle IRIS's elbow is fixed (q2 = q2*): only its torque loop is left."""
    model = iris_system()
    q = iris_reference(model).full_configuration(REST)
    a = effective_inertia(model, q)
    assert np.isfinite(a[0]) and a[0] > 0 and np.isinf(a[1])


def test_check_gains_without_a_period_is_refused() -> None:
    model = iris_system()
    g = Gains.from_mapping(IRIS_GAINS, 2, 1)
    with pytest.raises(ControllerError, match="period > 0"):
        check_gains(g.motion, g.torque, system=model)
    assert check_gains(g.motion, g.torque).sampled is None  # Lemma 1 only


def test_sampled_margin_needs_a_composed_controller() -> None:
    with pytest.raises(ControllerError, match="composed controller"):
        sampled_margin(object())
