import math

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.model.drives import Drives, JointDrive, reflect

# paper Table 1
J_M = (9.0e-6, 8.0e-6)
B_M = (5.4e-4, 6.4e-4)
GAMMA = (100.0, 50.0)


def test_reflect_formulas():
    assert reflect(2.0, 10.0) == pytest.approx(200.0)
    assert reflect(2.0, 10.0, "gamma^2") == pytest.approx(200.0)
    assert reflect(2.0, 10.0, "paper") == pytest.approx(220.0)


@pytest.mark.parametrize("ratio", [0.0, -3.0, math.inf, math.nan])
def test_reflect_rejects_bad_gear_ratio(ratio):
    with pytest.raises(fj.DriveError, match="gear ratio"):
        reflect(1.0, ratio)


def test_reflect_rejects_unknown_formula():
    with pytest.raises(fj.DriveError, match="'gamma\\^3'.*gamma\\^2.*paper"):
        reflect(1.0, 2.0, "gamma^3")


def test_iris_drives_paper_formula(iris):
    # docs/iris.md, drives: I_m = (0.0909, 0.0204), B_m = (5.454, 1.632), K_s = (10, 8.5)
    np.testing.assert_allclose(iris.rotor_inertia, [0.0909, 0.0204], rtol=1e-12)
    np.testing.assert_allclose(iris.rotor_damping, [5.454, 1.632], rtol=1e-12)
    np.testing.assert_allclose(iris.stiffness, [10.0, 8.5], rtol=1e-12)
    np.testing.assert_allclose(iris.torque_inertia, [0.0909 / 10.0, 0.0204 / 8.5], rtol=1e-12)
    np.testing.assert_allclose(iris.torque_damping, [5.454 / 10.0, 1.632 / 8.5], rtol=1e-12)


def test_iris_drives_gamma_squared_formula():
    robot = fj.load_iris("gamma^2")
    expected_inertia = [g * g * j for g, j in zip(GAMMA, J_M, strict=True)]
    expected_damping = [g * g * b for g, b in zip(GAMMA, B_M, strict=True)]
    np.testing.assert_allclose(robot.rotor_inertia, expected_inertia, rtol=1e-12)
    np.testing.assert_allclose(robot.rotor_damping, expected_damping, rtol=1e-12)
    np.testing.assert_allclose(robot.rotor_inertia, [0.09, 0.02], rtol=1e-12)


def test_load_iris_rejects_unknown_formula():
    with pytest.raises(fj.DriveError, match="'linear'"):
        fj.load_iris("linear")


def test_from_motor_uses_formula():
    d = JointDrive.from_motor(1e-5, 100.0, 12.0, motor_damping=1e-3, formula="paper")
    assert d.inertia == pytest.approx(100 * 101 * 1e-5)
    assert d.damping == pytest.approx(100 * 101 * 1e-3)
    assert d.stiffness == 12.0
    d2 = JointDrive.from_motor(1e-5, 100.0, 12.0)
    assert d2.inertia == pytest.approx(0.1) and d2.damping == 0.0


@pytest.mark.parametrize(
    ("kwargs", "name", "value"),
    [
        ({"inertia": 0.0, "damping": 0.1, "stiffness": 10.0}, "inertia", "0.0"),
        ({"inertia": -1.0, "damping": 0.1, "stiffness": 10.0}, "inertia", "-1.0"),
        ({"inertia": 1.0, "damping": 0.1, "stiffness": 0.0}, "stiffness", "0.0"),
        ({"inertia": 1.0, "damping": 0.1, "stiffness": -5.0}, "stiffness", "-5.0"),
        ({"inertia": 1.0, "damping": -0.1, "stiffness": 5.0}, "damping", "-0.1"),
        ({"inertia": math.inf, "damping": 0.1, "stiffness": 5.0}, "inertia", "inf"),
    ],
)
def test_joint_drive_rejects_non_physical_values(kwargs, name, value):
    with pytest.raises(fj.DriveError) as info:
        JointDrive(**kwargs)
    msg = str(info.value)
    assert name in msg and value in msg
    assert "give a physical" in msg  # the fix


def test_joint_drive_rejects_non_numbers():
    with pytest.raises(fj.DriveError, match="'abc'"):
        JointDrive("abc", 0.0, 1.0)  # type: ignore[arg-type]


def test_zero_damping_is_allowed():
    assert JointDrive(1.0, 0.0, 1.0).damping == 0.0


def test_drives_lookup_and_arrays():
    drives = Drives.of({"a": JointDrive(1.0, 0.1, 10.0), "b": JointDrive(2.0, 0.2, 20.0)})
    assert drives.names == ("a", "b")
    assert "a" in drives and "c" not in drives
    inertia, damping, stiffness = drives.arrays(["b", "a"])
    np.testing.assert_array_equal(inertia, [2.0, 1.0])
    np.testing.assert_array_equal(damping, [0.2, 0.1])
    np.testing.assert_array_equal(stiffness, [20.0, 10.0])
    with pytest.raises(fj.DriveError, match="'c'"):
        drives["c"]


def test_drives_reject_duplicates_and_non_drives():
    d = JointDrive(1.0, 0.1, 10.0)
    with pytest.raises(fj.DriveError, match="twice.*'a'"):
        Drives((("a", d), ("a", d)))
    with pytest.raises(fj.DriveError, match="JointDrive"):
        Drives((("a", 3.0),))  # type: ignore[arg-type]


def test_drives_scaled_and_with_drive():
    drives = Drives.uniform(["a", "b"], JointDrive(1.0, 0.5, 10.0))
    s = drives.scaled(inertia=1.3, damping=0.7, stiffness=2.0)
    assert s["a"] == JointDrive(1.3, 0.35, 20.0)
    replaced = drives.with_drive("b", JointDrive(9.0, 0.0, 9.0))
    assert replaced["b"].inertia == 9.0 and replaced["a"] == drives["a"]
    assert drives["b"].inertia == 1.0  # immutable original


def test_sidecar_round_trip(tmp_path):
    drives = Drives.of(
        {"j1": JointDrive(0.1, 0.2, 30.0), 'j "2"': JointDrive(0.4, 0.0, 5.5 + 1e-12)}
    )
    path = tmp_path / "arm.drives.toml"
    drives.save(path)
    assert Drives.load(path) == drives


def test_sidecar_motor_side_with_urdf_gear_ratio(tmp_path):
    path = tmp_path / "x.drives.toml"
    path.write_text(
        'formula = "paper"\n[joints.j1]\nmotor_inertia = 1e-5\nmotor_damping = 1e-3\n'
        "stiffness = 10.0\n"
    )
    drives = Drives.load(path, gear_ratios={"j1": 50.0})
    assert drives["j1"].inertia == pytest.approx(50 * 51 * 1e-5)
    with pytest.raises(fj.DriveError, match="no gear_ratio.*add gear_ratio"):
        Drives.load(path)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("[joints.j1]\ninertia = 1.0\n", "needs a stiffness"),
        (
            "[joints.j1]\ninertia = 1.0\nstiffness = 1.0\nspring = 3\n",
            "unknown keys \\['spring'\\]",
        ),
        ("[joints.j1]\ngear_ratio = 3.0\nstiffness = 1.0\n", "gear_ratio but no motor_inertia"),
        ("[joints.j1]\nstiffness = 1.0\n", "needs inertia"),
        ('formula = "cubic"\n[joints.j1]\ninertia = 1.0\nstiffness = 1.0\n', "'cubic'"),
        ("title = 'no joints'\n", "needs a \\[joints.NAME\\] table"),
        ("[joints.j1]\ninertia = 1.0\nstiffness = -2.0\n", "stiffness.*-2.0"),
        ("this is = = not toml", "not valid TOML"),
        ('[joints.j1]\ninertia = "heavy"\nstiffness = 1.0\n', "inertia must be a number.*'heavy'"),
        (
            "[joints.j1]\nmotor_inertia = 1e-5\ngear_ratio = 'x'\nstiffness = 1.0\n",
            "gear_ratio.*'x'",
        ),
    ],
)
def test_sidecar_errors_name_the_problem(tmp_path, text, pattern):
    path = tmp_path / "bad.drives.toml"
    path.write_text(text)
    with pytest.raises(fj.DriveError, match=pattern):
        Drives.load(path)


def test_missing_sidecar_file(tmp_path):
    with pytest.raises(fj.DriveError, match="does not exist"):
        Drives.load(tmp_path / "nope.toml")
