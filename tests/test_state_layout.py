"""The plant state's layout with rigid joints (flexjoint.plant.state_layout)."""

from __future__ import annotations

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.plant.state_layout import StateLayout


def _layout(iris: fj.FlexibleJointRobot, rigid: list[str]) -> StateLayout:
    return StateLayout(iris.with_drives(iris.drives.with_rigid(rigid)))


def test_split_and_full_state(iris: fj.FlexibleJointRobot) -> None:
    lay = _layout(iris, ["joint1"])
    assert (lay.n, lay.n_flexible, lay.size) == (2, 1, 6)
    x = np.array([0.1, 0.2, 0.3, 0.4, 0.25, 0.45])  # q (2), q' (2), q_m, q_m' of joint2
    s = lay.split(x)
    assert s.q.tolist() == [0.1, 0.2] and s.v.tolist() == [0.3, 0.4]
    assert s.qm.tolist() == [0.25] and s.vm.tolist() == [0.45]
    # the (4 n,) layout: joint1's rotor sits at its link
    assert lay.full_state(x).tolist() == [0.1, 0.2, 0.3, 0.4, 0.1, 0.25, 0.3, 0.45]
    assert "1 flexible joints" in lay.describe()


def test_no_rigid_joint_is_the_identity(iris: fj.FlexibleJointRobot) -> None:
    lay = StateLayout(iris)
    x = np.arange(8.0)
    assert lay.full_state(x) is x and lay.describe() == "(q, q', q_m, q_m')"


def test_rotor_vector_is_checked(iris: fj.FlexibleJointRobot) -> None:
    lay = _layout(iris, ["joint1"])
    assert lay.rotor(np.array([0.3]), "qm").tolist() == [0.3]
    with pytest.raises(fj.RobotModelError, match=r"qm must be 1 finite numbers.*\['joint2'\]"):
        lay.rotor(np.array([np.nan]), "qm")
