"""The same system with every unaligned joint turned into a z-axis joint of a rotated frame.

Pinocchio's revolute and prismatic joints about an arbitrary axis (``RU``, ``PU``) cost
more per pass than those about a frame axis: their transform is a general rotation
(Rodrigues' formula) and their motion subspace a dense column. A joint about the unit axis
``a`` is the same joint about ``z`` of its frame turned by a rotation ``R`` with
``R e_z = a``: its placement becomes ``M R``, and everything fixed to it (its body's
inertia, its children's placements, the constraint frames on it) is expressed in the
turned frame (``R^T`` on the left). Joint coordinates, world placements of bodies and
frames, hence ``D``, ``C q'``, ``G``, ``Psi``, ``J_c`` and ``lambda`` are those of the
original system to rounding (tests/test_native_aligned.py).

The compiled plant uses it (:class:`~flexjoint.plant.plant.Plant` outputs only such quantities);
the controller kernels keep the original frames, whose inertial parameters their
regressors (``Y``, ``P_hat``) are written in.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from flexjoint.native.codes import code
from flexjoint.native.description import SystemDescription

#: Each unaligned kind -> the z-axis kind that replaces it.
_ALIGNED = {"RU": "RZ", "PU": "PZ"}


def _turn(axis: np.ndarray) -> np.ndarray:
    """A rotation (3, 3) with ``R e_z = axis / |axis|``."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.asarray(pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), a).matrix())


def aligned(d: SystemDescription) -> SystemDescription:
    """``d`` with its unaligned joints about ``z`` of turned frames (``d`` if it has none)."""
    unaligned = {code("JointKind", k): code("JointKind", z) for k, z in _ALIGNED.items()}
    if not any(k in unaligned for k in d.joint_kinds):
        return d
    nj = len(d.joint_kinds)
    turn = [np.eye(3)] * (nj + 1)  # index 0: the universe
    kinds = list(d.joint_kinds)
    axes = np.array(d.axes)
    for i, kind in enumerate(d.joint_kinds):
        if kind in unaligned:
            turn[i + 1] = _turn(d.axes[i])
            kinds[i] = unaligned[kind]
            axes[i] = 0.0
    placements = np.array(d.placements)
    params = np.array(d.inertial_parameters)
    for i in range(nj):
        R_parent, R = turn[d.parents[i]], turn[i + 1]
        block = placements[4 * i : 4 * i + 3]
        block[:, :3] = R_parent.T @ block[:, :3] @ R
        block[:, 3] = R_parent.T @ block[:, 3]
        inertia = pin.Inertia.FromDynamicParameters(params[i])
        params[i] = pin.SE3(R, np.zeros(3)).actInv(inertia).toDynamicParameters()
    frames = np.array(d.frame_placements)
    for f, parent in enumerate(d.frame_parents):
        block = frames[4 * f : 4 * f + 3]
        block[:, :] = turn[parent].T @ block
    return dataclasses.replace(
        d,
        joint_kinds=tuple(kinds),
        placements=placements,
        axes=axes,
        inertial_parameters=params,
        frame_placements=frames,
    )


__all__ = ["aligned"]
