"""The batched joint loops (flexjoint.controllers.tuning.loop_batch) against the one-joint ones."""

from __future__ import annotations

import numpy as np
import pytest

from flexjoint.controllers.tuning.loop_batch import loop_matrices, loop_radii, torque_radii
from flexjoint.controllers.tuning.loops import (
    LoopJoint,
    joint_loop_matrix,
    radius,
    torque_loop_radius,
)

DRIVES = (
    LoopJoint(1.4e-4, 0.05, 0.5, 5000.0, 0.0),  # xarm7's joint7: a light link
    LoopJoint(2e-2, 0.05, 0.5, 5000.0, 2.0),  # with link damping
    LoopJoint(np.inf, 0.05, 0.5, 5000.0),  # a link that does not move
)


@pytest.mark.parametrize("drive", DRIVES)
@pytest.mark.parametrize("derivatives", ["difference", "model"])
def test_each_batched_matrix_is_the_scalar_one(drive, derivatives) -> None:
    rng = np.random.default_rng(0)
    w, wt = np.exp(rng.uniform(0.0, 8.5, (2, 4, 3)))  # rates 1 to 5000 1/s
    a = drive.a if np.isfinite(drive.a) else 1e-2
    G = np.stack([w * a, w, wt * drive.I_m / drive.K_s, wt], axis=-1)
    M = loop_matrices(drive, G, 1e-3, derivatives)
    r = loop_radii(drive, G, 1e-3, derivatives)
    assert M.shape == (4, 3, 6, 6) and r.shape == (4, 3)
    for i in range(4):
        for j in range(3):
            one = joint_loop_matrix(drive, tuple(G[i, j]), 1e-3, derivatives)
            assert np.array_equal(M[i, j], one)
            assert r[i, j] == radius(one)
    if np.isfinite(drive.a):  # (a link held has the eigenvalue 1 of p, p')
        assert np.any(r < 1.0) and np.any(r > 1.0)  # both kinds are in the batch


@pytest.mark.parametrize("drive", DRIVES)
def test_batched_torque_loops_are_the_scalar_ones(drive) -> None:
    K = np.geomspace(1e-5, 1e-1, 9)
    L = np.geomspace(1.0, 3000.0, 9)
    r = torque_radii(drive, K, L, 1e-3)
    assert np.array_equal(
        r, [torque_loop_radius(drive, k, lam, 1e-3) for k, lam in zip(K, L, strict=True)]
    )
