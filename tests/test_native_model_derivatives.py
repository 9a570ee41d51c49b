"""The compiled step with the model's derivatives equals the Python step.

``derivatives="model"`` and ``"model-backward"`` (TwoStageController._model_derivatives)
evaluate ``tau_sd`` at two jets and difference them with the jet step h: a rounding
difference of ``tau_sd`` (1e-16 relative) becomes ``1e-16 ||tau_sd|| / h`` in
``tau_sd'`` and ``/ h^2`` in ``tau_sd''``. The norm is native_recipe's with those
bounds: per tick, ``||native - python|| / (||python|| + a)``, ``a = 4 tau_bar / h`` for
``tau_sd'`` and ``8 tau_bar / h^2`` for ``tau_sd''`` (``tau_bar`` the tick's
``||tau_sd||``), ``a = 0`` for ``tau_sd``, ``z`` and ``P_hat``; ``u`` is pinned to the
Python torque stage on the native ``tau_sd, tau_sd', tau_sd''``. All <= 1e-12.
"""

from __future__ import annotations

import numpy as np
import pytest
from native_recipe import _rel, measurements, pair

from flexjoint.controllers.two_stage import TwoStageController

TOL = 1e-12


def replay_model(nat: TwoStageController, py: TwoStageController, name: str) -> dict[str, float]:
    """Step both over the case's measurements; the largest error of each signal."""
    h = py.jet_step
    worst: dict[str, float] = {}
    for m in measurements(name):
        P = py.state.P_hat
        terms = py.motion.desired_torque(m.t, m.q, m.dq, py.state.z, P)
        ddq = py.motion.link_acceleration(m.q, m.dq, m.tau_s, P, terms)
        a, b = nat.step(m), py.step(m)
        tau_bar = float(np.abs(b.tau_sd).max())
        errors = {
            "tau_sd": _rel(a.tau_sd, b.tau_sd),
            "tau_sd_dot": _rel(a.extras["tau_sd_dot"], b.extras["tau_sd_dot"], 4 * tau_bar / h),
            "tau_sd_ddot": _rel(
                a.extras["tau_sd_ddot"], b.extras["tau_sd_ddot"], 8 * tau_bar / h**2
            ),
            "z (after)": _rel(nat.state.z, py.state.z),
        }
        if py.state.P_hat is not None:
            errors["P_hat (after)"] = _rel(nat.state.P_hat, py.state.P_hat)
        u, _ = py.torque.control(m, a.tau_sd, a.extras["tau_sd_dot"], a.extras["tau_sd_ddot"], ddq)
        errors["u | native tau_sd"] = _rel(a.u, u)
        assert list(a.extras) == list(b.extras)
        for key, value in errors.items():
            worst[key] = max(worst.get(key, 0.0), value)
    return worst


@pytest.mark.parametrize("derivatives", ["model", "model-backward"])
@pytest.mark.parametrize(
    ("name", "spec"),
    [
        ("iris", "known"),
        ("iris", "adaptive+robust"),
        ("panda", "known+single"),  # link friction, 7 joints
        ("panda-line", "known"),  # kappa = 2
        ("ur5-free", "adaptive-base+robust"),  # kappa = 0: ABA at the jets
    ],
)
def test_the_compiled_model_derivatives_are_pythons(name: str, spec: str, derivatives: str) -> None:
    nat, py = pair(name, spec, derivatives=derivatives)
    assert nat.derivatives == py.derivatives == derivatives
    worst = replay_model(nat, py, name)
    bad = {k: v for k, v in worst.items() if not v <= TOL}
    assert not bad, f"native differs from python: {bad} (all: {worst})"
    # the model's derivatives, not differences: the first tick has none to take
    fresh, _ = pair(name, spec, derivatives=derivatives)
    first = fresh.step(measurements(name)[0])
    assert np.abs(first.extras["tau_sd_dot"]).max() > 0


def test_the_norm_tells_one_sided_jets_from_central_ones() -> None:
    """The norm is strict enough to see the other formula (a wrong jet)."""
    nat, _ = pair("iris", "known", derivatives="model-backward")
    _, py = pair("iris", "known", derivatives="model")
    worst = replay_model(nat, py, "iris")
    assert worst["tau_sd_ddot"] > 1e-6 or worst["tau_sd_dot"] > 1e-6, worst
