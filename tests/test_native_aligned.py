"""flexjoint.native.aligned: unaligned joints turned into z-axis joints give the same dynamics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import IRIS_RADIUS, require_native

import flexjoint as fj
from flexjoint import native
from flexjoint.native.aligned import aligned
from flexjoint.native.codes import code

RNG = np.random.default_rng(11)

# Three revolute joints about skew axes (one antiparallel to z, one tilted) and a prismatic
# joint about a skew axis, with off-diagonal inertias: every branch of the turn.
SKEW_URDF = """<?xml version="1.0"?>
<robot name="skew">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.1 0.02 0" rpy="0.1 0.2 0.3"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0.001" ixz="0.002" iyy="0.03" iyz="0.0005" izz="0.025"/>
    </inertial></link>
  <link name="l2"><inertial><origin xyz="0.2 0 0.05" rpy="0 0.4 0"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0.0" ixz="0.001" iyy="0.02" iyz="0.0" izz="0.015"/>
    </inertial></link>
  <link name="l3"><inertial><origin xyz="0.05 0.1 0" rpy="0.3 0 0.1"/><mass value="1"/>
    <inertia ixx="0.005" ixy="0.0002" ixz="0.0" iyy="0.006" iyz="0.0001" izz="0.004"/>
    </inertial></link>
  <link name="l4"><inertial><origin xyz="0 0 0.05"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0.3 -0.8 0.52"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.25 0.05 0" rpy="0 0.3 0.1"/><axis xyz="1 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/></joint>
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.2" upper="0.2" effort="50" velocity="1"/></joint>
  <joint name="jt" type="fixed"><parent link="l4"/><child link="tool"/>
    <origin xyz="0.05 0.02 0.1"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def skew() -> fj.FlexibleJointRobot:
    return fj.load_urdf(SKEW_URDF, default_drives=True)


def _pair(system: fj.ConstrainedRobot) -> tuple[object, object]:
    """(native plant kernel on the aligned description, one on the original)."""
    r = system.robot
    module = native.plant_module()
    plants = []
    for align in (True, False):
        plants.append(
            module.Plant(
                native.native_system(system, align=align),
                r.stiffness,
                r.rotor_damping,
                r.rotor_inertia,
                2.0,
                *native.plant_rigid_args(r),
            )
        )
    return plants[0], plants[1]


def test_every_unaligned_joint_becomes_a_z_joint(skew) -> None:
    require_native()
    d = native.system_description(fj.ConstrainedRobot(skew, []))
    kinds = {code("JointKind", k) for k in ("RU", "PU")}
    assert sum(k in kinds for k in d.joint_kinds) == 4  # the test covers all four joints
    a = aligned(d)
    assert not any(k in kinds for k in a.joint_kinds)
    assert np.all(a.axes == 0.0)
    # the frames did turn (else the test below would compare a system with itself)
    assert np.max(np.abs(a.placements - d.placements)) > 0.1
    assert aligned(a) is a  # nothing left to align


@pytest.mark.parametrize("constrained", [False, True])
def test_aligned_plant_has_the_same_dynamics(skew, constrained) -> None:
    require_native()
    q0 = np.array([0.3, -0.4, 0.5, 0.05])
    constraints = []
    if constrained:
        data = skew.model.createData()
        pin.framesForwardKinematics(skew.model, data, q0)
        fid = skew.model.getFrameId("tool")
        constraints = [fj.Plane("tool", data.oMf[fid].translation, (0.2, 0.3, 1.0))]
    system = fj.ConstrainedRobot(skew, constraints, q_ref=q0)
    fast, slow = _pair(system)
    for _ in range(5):
        n = system.n
        x = np.concatenate([q0 + 0.01 * RNG.normal(size=n), RNG.normal(size=n)] * 2)
        u = RNG.normal(size=n)
        a, b = fast.derivative(x, u), slow.derivative(x, u)
        assert np.max(np.abs(a - b)) <= 1e-11 * max(1.0, np.max(np.abs(b)))
        if constrained:
            la, lb = fast.constraint_force(x, u), slow.constraint_force(x, u)
            assert np.max(np.abs(la - lb)) <= 1e-10 * max(1.0, np.max(np.abs(lb)))


def test_the_iris_plant_is_aligned_and_matches_python(iris) -> None:
    require_native()
    circle = fj.Sphere("tool", (0.0, 0.0, 0.0), IRIS_RADIUS)
    system = fj.ConstrainedRobot(iris, circle, independent=["joint1"])
    d = native.system_description(system)
    assert code("JointKind", "RU") in d.joint_kinds  # IRIS's axes are (0, -1, 0)
    fast, slow = fj.Plant(system, backend="native"), fj.Plant(system, backend="python")
    q = system.project(np.array([-np.pi / 2, np.pi / 3]))
    x = np.concatenate([q, [0.3, -0.2], q + 0.01, [0.1, 0.4]])
    u = np.array([1.0, -2.0])
    assert np.max(np.abs(fast.derivative(x, u) - slow.derivative(x, u))) < 1e-11
