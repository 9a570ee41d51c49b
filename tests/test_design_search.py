"""The rate search of the gain design (flexjoint.controllers.tuning.search).

The batched search must reach exactly the rate the one-at-a-time search of the design
before it reached (grid to the first unstable rate, then 16 bisections), here written
out plainly as the slow reference.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexjoint.controllers.tuning.loops import (
    LoopJoint,
    joint_loop_matrix,
    radius,
    torque_loop_radius,
)
from flexjoint.controllers.tuning.search import (
    GRID,
    joint_stable,
    largest,
    motion_rates,
    torque_rate,
)


def sequential(stable, T: float) -> float:
    """The search as design_gains ran it before issue 19: one rate at a time."""
    good, bad = 0.0, None
    for x in GRID:
        if stable(x / T):
            good = x / T
        else:
            bad = x / T
            break
    if good == 0.0:
        return 0.0
    if bad is None:
        return good
    for _ in range(16):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if stable(mid) else (good, mid)
    return good


def batch_of(scalar_tests):
    def stable(rows, w):
        return np.array([[scalar_tests[r](x) for x in row] for r, row in zip(rows, w, strict=True)])

    return stable


@pytest.mark.parametrize("T", [1e-3, 2.5e-4])
def test_largest_is_the_sequential_search(T) -> None:
    rng = np.random.default_rng(3)
    limits = list(rng.uniform(0.0, 4.0, 10) / T) + [0.0, 1e9]  # none stable, all stable
    # not monotonic: stable below the limit except in a window
    tests = [lambda w, c=c, hole=0.37 * c: (w < c) and not (0.95 * hole < w < hole) for c in limits]
    got = largest(batch_of(tests), T, len(tests))
    want = [sequential(t, T) for t in tests]
    assert np.array_equal(got, want)
    assert got[-2] == 0.0 and got[-1] == GRID[-1] / T


def test_the_joint_searches_are_the_sequential_ones() -> None:
    T, m = 1e-3, 2.0
    fs = (1.0, np.sqrt(m), m)
    for d in (LoopJoint(1.4e-4, 0.05, 0.5, 5000.0, 0.0), LoopJoint(3e-2, 0.05, 0.5, 5000.0, 1.0)):
        I_ts, B_ts = d.I_m / d.K_s, d.B_m / d.K_s

        def torque_ok(w, d=d, I_ts=I_ts, B_ts=B_ts):
            k = max(w * I_ts - B_ts, 0.1 * w * I_ts)
            return all(torque_loop_radius(d, f * k, f * w, T) < 1.0 for f in fs)

        w_t = torque_rate(d, T, m)
        assert w_t == sequential(torque_ok, T) and w_t > 0
        rates = motion_rates((d,), w_t, T, "difference", m)
        for omega_l, omega_t in rates[::4]:
            kt = max(omega_t * I_ts - B_ts, 0.1 * omega_t * I_ts)
            k0 = 1.5 / (4.0 * omega_t * omega_t * kt)

            def joint_ok(w, d=d, kt=kt, lt=omega_t, k0=k0):
                g = (max(w * d.a, k0), w, kt, lt)
                return all(
                    radius(joint_loop_matrix(d, tuple(f * x for x in g), T, "difference")) < 1
                    for f in fs
                )

            assert omega_l == sequential(joint_ok, T)


def test_joint_stable_needs_every_factor_and_damping() -> None:
    d0, d1 = LoopJoint(1e-2, 0.05, 0.5, 5000.0, 0.0), LoopJoint(1e-2, 0.05, 0.5, 5000.0, 3.0)
    g = np.array([[w * 1e-2, w, 1e-4, 100.0] for w in np.geomspace(10, 3000, 12)])
    both = joint_stable((d0, d1), g, 1e-3, "difference", 2.0)
    for row, ok in zip(g, both, strict=True):
        radii = [
            radius(joint_loop_matrix(d, tuple(f * row), 1e-3, "difference"))
            for f in (1.0, np.sqrt(2.0), 2.0)
            for d in (d0, d1)
        ]
        assert ok == all(r < 1.0 for r in radii)
    assert both.any() and not both.all()
