import warnings

import numpy as np
import pytest
from hostile_fixtures import two_link_urdf

import flexjoint as fj
from flexjoint.model.drives import Drives, JointDrive
from flexjoint.model.loading import data_path
from flexjoint.model.robot import RobotSource, default_drive

DRIVES = Drives.uniform(["j1", "j2"], JointDrive(0.1, 0.2, 50.0))


def test_load_urdf_string():
    robot = fj.load_urdf(two_link_urdf(), DRIVES)
    assert robot.n == 2 and robot.joint_names == ("j1", "j2")
    assert robot.name == "twolink"
    assert robot.source is not None and robot.source.kind == "urdf-string"
    np.testing.assert_array_equal(robot.stiffness, [50.0, 50.0])


def test_load_urdf_file_with_sidecar(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(two_link_urdf())
    Drives.uniform(["j1", "j2"], JointDrive(0.3, 0.0, 7.0)).save(tmp_path / "arm.drives.toml")
    robot = fj.load_urdf(urdf)
    np.testing.assert_array_equal(robot.rotor_inertia, [0.3, 0.3])
    assert robot.source.kind == "urdf-file"
    again = fj.model.load_robot(robot.source)  # rebuilt from its source (sidecar found again)
    np.testing.assert_array_equal(again.stiffness, [7.0, 7.0])


def test_transmission_gives_default_gear_ratio(tmp_path):
    transmission = """<transmission name="t2">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="j2"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
      <actuator name="m2"><mechanicalReduction>40</mechanicalReduction></actuator>
    </transmission>"""
    urdf = tmp_path / "geared.urdf"
    urdf.write_text(two_link_urdf(extra=transmission))
    (tmp_path / "geared.drives.toml").write_text(
        "[joints.j1]\ninertia = 0.1\nstiffness = 10.0\n"
        "[joints.j2]\nmotor_inertia = 1e-5\nstiffness = 10.0\n"
    )
    robot = fj.load_urdf(urdf)
    assert robot.rotor_inertia[1] == pytest.approx(40.0**2 * 1e-5)


def test_malformed_urdf_string():
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf("<robot name='x'><link name='a'></robot>", DRIVES)
    msg = str(info.value)
    assert "URDF string" in msg and "not well-formed XML" in msg and "fix the URDF" in msg


def test_not_a_robot_root():
    with pytest.raises(fj.RobotModelError, match="root element is <sdf>.*needs <robot>"):
        fj.load_urdf("<sdf version='1.6'><model name='m'/></sdf>", DRIVES)


def test_pinocchio_rejection_becomes_robot_model_error():
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf(two_link_urdf(joint_type="telescopic"), DRIVES)
    msg = str(info.value)
    # Pinocchio's terse error, explained by yourdfpy's validation
    assert "Pinocchio cannot build it" in msg and "'type' attribute" in msg
    assert "fix the URDF" in msg


def test_old_style_transmission_and_bad_reduction(tmp_path):
    old = """<transmission name="t2" type="pr2_mechanism_model/SimpleTransmission">
      <joint name="j2"/><actuator name="m2"/><mechanicalReduction>25</mechanicalReduction>
    </transmission>"""
    sidecar = "[joints.j1]\ninertia = 0.1\nstiffness = 10.0\n"
    sidecar += "[joints.j2]\nmotor_inertia = 1e-5\nstiffness = 10.0\n"
    urdf = tmp_path / "old.urdf"
    urdf.write_text(two_link_urdf(extra=old))
    (tmp_path / "old.drives.toml").write_text(sidecar)
    assert fj.load_urdf(urdf).rotor_inertia[1] == pytest.approx(25.0**2 * 1e-5)
    urdf.write_text(two_link_urdf(extra=old.replace(">25<", ">lots<")))
    # refused where the sidecar uses it (j2 has motor_inertia and no gear_ratio) ...
    with pytest.raises(fj.DriveError, match="j2.gear_ratio must be a number.*lots.*'t2'"):
        fj.load_urdf(urdf)
    # ... and never where nothing reads it
    (tmp_path / "old.drives.toml").write_text(
        sidecar.replace("motor_inertia = 1e-5", "inertia = 1")
    )
    assert fj.load_urdf(urdf).rotor_inertia[1] == 1.0
    (tmp_path / "old.drives.toml").unlink()
    with pytest.warns(fj.AssumptionWarning, match="1 <transmission> element \\(t2;"):
        fj.load_urdf(urdf, default_drives=True)


def test_missing_urdf_file(tmp_path):
    with pytest.raises(fj.RobotModelError, match="does not exist"):
        fj.load_urdf(tmp_path / "none.urdf", DRIVES)


def test_negative_link_mass():
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf(two_link_urdf(mass2="-0.5"), DRIVES)
    msg = str(info.value)
    assert "'l2'" in msg and "'-0.5'" in msg and "masses must be >= 0" in msg


@pytest.mark.parametrize("kwargs", [{"mass2": "0.0"}, {"inertial2": False}])
def test_moving_body_without_mass(kwargs):
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf(two_link_urdf(**kwargs), DRIVES)
    msg = str(info.value)
    assert "'j2'" in msg and "mass 0.0" in msg and "fix its <inertial>" in msg


def test_multi_dof_joint_rejected():
    text = two_link_urdf(joint_type="floating")
    with pytest.raises(fj.RobotModelError, match="'j2'.*1-dof joints.*lock it"):
        fj.load_urdf(text, DRIVES)


def test_drive_for_a_joint_that_does_not_exist():
    drives = DRIVES.with_drive("elbow", JointDrive(0.1, 0.0, 1.0))
    with pytest.raises(fj.DriveError) as info:
        fj.load_urdf(two_link_urdf(), drives)
    msg = str(info.value)
    assert "'elbow'" in msg and "['j1', 'j2']" in msg


def test_joint_without_drive():
    with pytest.raises(fj.DriveError, match="no drive for joints \\['j2'\\].*lock the joint"):
        fj.load_urdf(two_link_urdf(), {"j1": JointDrive(0.1, 0.0, 1.0)})


def test_no_drives_at_all():
    """One rule: generic drives, said in a warning unless asked for; refused on request."""
    with pytest.raises(fj.DriveError, match="default_drives=True"):
        fj.load_urdf(two_link_urdf(), default_drives=False)
    with pytest.warns(fj.AssumptionWarning, match="generic on all 2 joints"):
        robot = fj.load_urdf(two_link_urdf())
    assert robot.drives["j1"] == default_drive()
    assert robot.source is not None and robot.source.drives_origin == "generic"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = fj.load_urdf(two_link_urdf(), default_drives=True)
    assert again.drives == robot.drives


def test_lock_unknown_joint():
    with pytest.raises(fj.model.UnknownNameError, match="'wrist'.*\\['j1', 'j2'\\]"):
        fj.load_urdf(two_link_urdf(), DRIVES, locked_joints=["wrist"])


def test_lock_joint():
    robot = fj.load_urdf(
        two_link_urdf(),
        {"j1": JointDrive(0.1, 0.0, 1.0)},
        locked_joints=["j2"],
        lock_configuration=np.array([0.0, 0.5]),
    )
    assert robot.joint_names == ("j1",)
    assert robot.source.lock_configuration == (0.0, 0.5)
    with pytest.raises(fj.RobotModelError, match="lock_configuration must have shape \\(2,\\)"):
        fj.load_urdf(two_link_urdf(), DRIVES, locked_joints=["j2"], lock_configuration=np.zeros(3))


def test_panda_fingers_locked(panda):
    assert panda.n == 7
    assert panda.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert panda.drives["panda_joint1"] == default_drive()
    assert panda.model.existFrame("panda_hand_tcp")


def test_ur5(ur5):
    assert ur5.n == 6 and ur5.model.existFrame("tool0")


def test_unknown_example_robot():
    with pytest.raises(fj.RobotModelError, match="no robot 'r2d2'"):
        fj.load_example_robot("r2d2")


def test_iris_files_ship_with_the_package(iris):
    assert data_path("iris.urdf").exists() and data_path("iris.drives.toml").exists()
    assert iris.joint_names == ("joint1", "joint2") and iris.name == "iris"


@pytest.mark.parametrize("name", ["iris", "panda", "string"])
def test_load_robot_rebuilds_from_source(name, iris, panda):
    robot = {"iris": iris, "panda": panda, "string": fj.load_urdf(two_link_urdf(), DRIVES)}[name]
    source = RobotSource.from_dict(robot.source.to_dict())
    assert source == robot.source
    again = fj.model.load_robot(source, robot.drives if name == "string" else None)
    assert again.joint_names == robot.joint_names
    np.testing.assert_array_equal(again.inertial_parameters(), robot.inertial_parameters())
    np.testing.assert_array_equal(again.rotor_inertia, robot.rotor_inertia)


def test_load_robot_unknown_kind():
    with pytest.raises(fj.RobotModelError, match="unknown robot source kind 'sdf'"):
        fj.model.load_robot({"kind": "sdf", "location": "x"})
