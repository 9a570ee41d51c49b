"""Rigid joints in drives and robot: JointDrive(stiffness=None), Drives.with_rigid, masks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import flexjoint as fj
from flexjoint import Drives, JointDrive


def test_rigid_drive_has_no_spring() -> None:
    d = JointDrive.rigid_drive(0.2, 0.5)
    assert d.rigid and d.stiffness is None
    assert (d.inertia, d.damping) == (0.2, 0.5)
    assert JointDrive(0.2, 0.5, None) == d
    assert not JointDrive(0.2, 0.5, 10.0).rigid
    assert d.scaled(inertia=2.0, stiffness=3.0) == JointDrive(0.4, 0.5, None)


@pytest.mark.parametrize("k", [0.0, -1.0, float("nan"), float("inf")])
def test_non_positive_stiffness_is_still_an_error(k: float) -> None:
    with pytest.raises(fj.DriveError, match="stiffness=None makes a rigid joint"):
        JointDrive(0.1, 0.0, k)


def test_with_rigid_keeps_inertia_and_damping() -> None:
    drives = Drives.of({"a": JointDrive(1.0, 0.1, 10.0), "b": JointDrive(2.0, 0.2, 20.0)})
    mixed = drives.with_rigid(["b"])
    assert mixed["a"] == drives["a"]
    assert mixed["b"] == JointDrive(2.0, 0.2, None)
    assert mixed.rigid_names == ("b",)
    assert list(mixed.flexible(["a", "b"])) == [True, False]
    assert list(mixed.stiffness(["b", "a"])) == [10.0]
    with pytest.raises(fj.DriveError, match="rigid"):
        mixed.arrays(["a", "b"])


def test_with_rigid_unknown_name_lists_joints() -> None:
    drives = Drives.of({"a": JointDrive(1.0, 0.1, 10.0)})
    with pytest.raises(fj.DriveError, match=r"\['zz'\].*\['a'\]"):
        drives.with_rigid(["zz"])
    with pytest.raises(fj.DriveError, match=r"with_rigid\(\['a'\]\)"):
        drives.with_rigid("a")


def test_sidecar_round_trip(tmp_path) -> None:  # type: ignore[no-untyped-def]
    drives = Drives.of({"a": JointDrive(1.0, 0.1, 10.0), "b": JointDrive.rigid_drive(2.0, 0.2)})
    path = tmp_path / "arm.drives.toml"
    drives.save(path)
    text = path.read_text()
    assert "rigid = true" in text
    assert Drives.load(path) == drives


def test_sidecar_rigid_errors(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "d.toml"
    path.write_text("[joints.a]\ninertia = 1.0\nrigid = true\nstiffness = 3.0\n")
    with pytest.raises(fj.DriveError, match="rigid = true and a stiffness"):
        Drives.load(path)
    path.write_text('[joints.a]\ninertia = 1.0\nrigid = "yes"\n')
    with pytest.raises(fj.DriveError, match="'yes'"):
        Drives.load(path)
    path.write_text("[joints.a]\nmotor_inertia = 1e-4\ngear_ratio = 100.0\nrigid = true\n")
    d = Drives.load(path)["a"]
    assert d.rigid and d.inertia == pytest.approx(1.0)


def test_robot_masks_and_armature(ur5: fj.FlexibleJointRobot) -> None:
    wrist = ("wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
    robot = ur5.with_drives(ur5.drives.with_rigid(wrist))
    assert robot.n == 6 and robot.n_flexible == 3
    assert robot.rigid_joints == wrist
    assert robot.flexible_joints == ur5.joint_names[:3]
    assert list(robot.flexible) == [True] * 3 + [False] * 3
    assert robot.stiffness.shape == (3,) and robot.torque_inertia.shape == (3,)
    assert robot.rotor_inertia.shape == (6,)
    assert robot.state_size == 18
    # D(q) is the link inertia plus the rigid rotors' inertia on the diagonal
    q = np.array([0.3, -1.2, 1.4, -1.6, -1.4, 0.4])
    extra = np.diag(np.where(robot.flexible, 0.0, robot.rotor_inertia))
    assert np.allclose(robot.mass_matrix(q), ur5.mass_matrix(q) + extra, rtol=0, atol=1e-12)
    assert np.all(np.asarray(ur5.model.armature) == 0.0)
    # the kinetic energy of the rigid rotors is in Pinocchio's kinetic energy
    v = np.linspace(-1.0, 1.0, 6)
    assert robot.kinetic_energy(q, v) == pytest.approx(
        ur5.kinetic_energy(q, v) + 0.5 * v @ extra @ v, rel=1e-13
    )
    # with_drives back to all-flexible clears the armature
    back = robot.with_drives(ur5.drives)
    assert np.all(np.asarray(back.model.armature) == 0.0) and back.n_flexible == 6
    with pytest.raises(fj.DriveError, match="wrist_1_joint"):
        robot.require_flexible([0, 3], "a torque stage")


def test_all_rigid_robot(ur5: fj.FlexibleJointRobot) -> None:
    robot = ur5.with_drives(ur5.drives.with_rigid(ur5.joint_names))
    assert robot.n_flexible == 0 and robot.stiffness.shape == (0,)
    assert robot.state_size == 12
    model = pin.Model(robot.model)
    assert np.allclose(model.armature, robot.rotor_inertia)


def test_no_rigid_joint_is_todays_robot(iris: fj.FlexibleJointRobot) -> None:
    # with_rigid([]) changes nothing: the same arrays and the same plant derivative, bit for bit
    same = iris.with_drives(iris.drives.with_rigid([]))
    assert same.n_flexible == iris.n and not same.has_rigid
    np.testing.assert_array_equal(same.stiffness, iris.stiffness)
    np.testing.assert_array_equal(np.asarray(same.model.armature), 0.0)
    a, b = fj.Plant(fj.ConstrainedRobot(iris, [])), fj.Plant(fj.ConstrainedRobot(same, []))
    x, u = np.array([0.3, 0.8, 0.1, -0.2, 0.35, 0.7, 0.0, 0.1]), np.array([0.2, 0.1])
    np.testing.assert_array_equal(a.derivative(x, u), b.derivative(x, u))
