"""The documentation stays true: the claims of docs/errata.md hold."""

from __future__ import annotations

import numpy as np

import flexjoint as fj

A1, A2, A3 = 0.1499, 0.0311, 0.0235  # paper Table 1


def _printed_terms(q: np.ndarray, v: np.ndarray, h11_factor: float):
    """Section 4's D(q) with H11 = a1 + factor a3 cos q2, its D', and the printed C(q, q')."""
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    D = np.array([[A1 + h11_factor * A3 * c2, A2 + A3 * c2], [A2 + A3 * c2, A2]])
    dD_dq2 = np.array([[-h11_factor * A3 * s2, -A3 * s2], [-A3 * s2, 0.0]])
    h = A3 * s2
    # the printed C q' = [-h q2'^2 - 2 h q1' q2', h q1'^2] as a matrix times q'
    C = np.array([[-h * v[1], -h * (v[0] + v[1])], [h * v[0], 0.0]])
    return D, dD_dq2 * v[1], C


def test_printed_h11_breaks_skew_symmetry() -> None:
    """Erratum 1: only H11 = a1 + 2 a3 cos q2 makes D' - 2C skew with the printed C."""
    rng = np.random.default_rng(11)
    iris = fj.load_iris()
    worst_printed = 0.0
    for _ in range(20):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.normal(0.0, 2.0, 2)
        D2, dD2, C = _printed_terms(q, v, 2.0)
        N2 = dD2 - 2 * C
        np.testing.assert_allclose(N2 + N2.T, 0.0, atol=1e-15)
        np.testing.assert_allclose(iris.mass_matrix(q), D2, atol=1e-12)
        _, dD1, _ = _printed_terms(q, v, 1.0)
        N1 = dD1 - 2 * C
        # the (1, 1) entry of D' - 2C is h q2' with the printed H11
        np.testing.assert_allclose(N1[0, 0], A3 * np.sin(q[1]) * v[1], atol=1e-15)
        worst_printed = max(worst_printed, float(np.abs(N1 + N1.T).max()))
    assert worst_printed > 1e-2
