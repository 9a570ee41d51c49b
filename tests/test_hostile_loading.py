"""Hostile inputs to robot loading and drives: each gives a flexjoint error naming the bad value."""

import math

import pytest
from hostile_fixtures import ARM_URDF, DRIVES, element, mutated, set_attr

import flexjoint as fj
from flexjoint.model.drives import Drives, JointDrive, reflect


def _remove(parent_path: str, child_path: str):
    def change(root):
        parent = root if parent_path == "." else element(root, parent_path)
        parent.remove(element(parent, child_path))

    return change


def _append(xml: str):
    import xml.etree.ElementTree as ET

    return lambda root: root.append(ET.fromstring(xml))


L1 = "link[@name='l1']"
L2 = "link[@name='l2']"
J2 = "joint[@name='j2']"

# (mutation of ARM_URDF, exception type, substrings the message must contain)
URDF_CASES = [
    ("neg-mass", set_attr(f"{L2}/inertial/mass", "value", "-1"), ["'l2'", "'-1'", ">= 0"]),
    ("nan-mass", set_attr(f"{L2}/inertial/mass", "value", "nan"), ["'l2'", "'nan'"]),
    ("inf-mass", set_attr(f"{L2}/inertial/mass", "value", "inf"), ["'l2'", "'inf'"]),
    (
        "spaced-mass",
        set_attr(f"{L2}/inertial/mass", "value", " 3 "),
        ["parser reports", "Link [l2]", "is not a float"],
    ),
    ("text-mass", set_attr(f"{L1}/inertial/mass", "value", "heavy"), ["'l1'", "'heavy'"]),
    ("neg-iyy", set_attr(f"{L2}/inertial/inertia", "iyy", "-0.5"), ["'l2'", "semi-definite"]),
    ("neg-ixx", set_attr(f"{L1}/inertial/inertia", "ixx", "-0.01"), ["'l1'", "semi-definite"]),
    (
        "big-product",
        set_attr(f"{L2}/inertial/inertia", "ixy", "0.5"),
        ["'l2'", "semi-definite", "ixx=0.01"],
    ),
    ("triangle", set_attr(f"{L2}/inertial/inertia", "izz", "0.05"), ["'l2'", "triangle", "0.05"]),
    ("text-inertia", set_attr(f"{L2}/inertial/inertia", "ixx", "x"), ["'l2'", "ixx", "'x'"]),
    ("nan-inertia", set_attr(f"{L2}/inertial/inertia", "iyz", "nan"), ["'l2'", "iyz", "'nan'"]),
    (
        "inertial-origin",
        set_attr(f"{L2}/inertial/origin", "xyz", "0.1 0"),
        ["'l2'", "inertial origin xyz", "'0.1 0'"],
    ),
    ("dup-link", _append('<link name="l1"/>'), ["['l1']", "used twice"]),
    (
        "dup-joint",
        lambda r: [
            _append('<link name="extra"/>')(r),
            _append(
                '<joint name="j2" type="fixed"><parent link="tool"/><child link="extra"/></joint>'
            )(r),
        ],
        ["'j2'", "used twice"],
    ),
    ("missing-parent", set_attr(f"{J2}/parent", "link", "ghost"), ["'j2'", "'ghost'", "parent"]),
    ("missing-child", set_attr(f"{J2}/child", "link", "phantom"), ["'j2'", "'phantom'", "child"]),
    ("no-parent", _remove(J2, "parent"), ["'j2'", "<parent link"]),
    ("no-child", _remove(J2, "child"), ["'j2'", "<child link"]),
    ("no-joint-name", lambda r: element(r, J2).attrib.pop("name"), ["<joint> has no name"]),
    ("no-link-name", lambda r: element(r, "link[@name='tool']").attrib.pop("name"), ["<link>"]),
    (
        "loop",
        _append('<joint name="back" type="revolute"><parent link="l2"/><child link="l1"/></joint>'),
        ["kinematic loop", "'l1'", "'j1'", "'back'"],
    ),
    ("self-joint", set_attr(f"{J2}/child", "link", "l1"), ["'j2'", "'l1'"]),
    ("two-roots", _append('<link name="island"/>'), ["'island'", "not connected"]),
    (
        "mimic",
        lambda r: element(r, J2).append(_mimic()),
        ["'j2'", "mimic", "'j1'"],
    ),
    ("zero-axis", set_attr(f"{J2}/axis", "xyz", "0 0 0"), ["'j2'", "zero axis"]),
    ("short-axis", set_attr(f"{J2}/axis", "xyz", "1 0"), ["'j2'", "axis", "'1 0'"]),
    ("text-origin", set_attr(f"{J2}/origin", "xyz", "a b c"), ["'j2'", "origin xyz", "'a b c'"]),
    ("nan-origin", set_attr(f"{J2}/origin", "rpy", "0 nan 0"), ["'j2'", "origin rpy"]),
    ("telescopic", set_attr(J2, "type", "telescopic"), ["telescopic", "Pinocchio"]),
    ("floating", set_attr(J2, "type", "floating"), ["'j2'", "nq=7"]),
    ("planar", set_attr(J2, "type", "planar"), ["'j2'", "nq=4"]),
    ("massless-body", set_attr(f"{L2}/inertial/mass", "value", "0"), ["'j2'", "mass 0.0"]),
    ("no-inertial", _remove(L2, "inertial"), ["'j2'", "mass 0.0"]),
    (
        "all-fixed",
        lambda r: [j.set("type", "fixed") for j in r.findall("joint")],
        ["no moving joint"],
    ),
    ("no-links", lambda r: [r.remove(c) for c in list(r)], ["no <link>"]),
]


def _mimic():
    import xml.etree.ElementTree as ET

    return ET.fromstring('<mimic joint="j1" multiplier="1"/>')


@pytest.mark.parametrize(
    ("change", "parts"), [c[1:] for c in URDF_CASES], ids=[c[0] for c in URDF_CASES]
)
def test_impossible_urdf_is_refused(change, parts):
    drives = (
        Drives.uniform(["j1"], JointDrive(0.1, 0.2, 50.0))
        if parts == ["no moving joint"]
        else DRIVES
    )
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf(mutated(change), drives)
    for part in parts:
        assert part in str(info.value), (part, str(info.value))


@pytest.mark.parametrize(
    ("text", "parts"),
    [
        ("<robot name='x'><link name='a'>", ["not well-formed XML"]),
        ("<robotx name='x'><link name='a'/></robotx>", ["<robotx>", "<robot>"]),
        ("", ["empty"]),
        ("   ", ["empty"]),
    ],
    ids=["broken-xml", "wrong-root", "empty", "blank"],
)
def test_bad_urdf_text(text, parts):
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf(text, DRIVES)
    assert all(p in str(info.value) for p in parts), str(info.value)


def test_urdf_path_that_is_a_folder(tmp_path):
    with pytest.raises(fj.RobotModelError, match="is a folder") as info:
        fj.load_urdf(tmp_path, DRIVES)
    assert str(tmp_path) in str(info.value)


def test_urdf_path_that_does_not_exist(tmp_path):
    with pytest.raises(fj.RobotModelError, match="does not exist") as info:
        fj.load_urdf(tmp_path / "arm.urdf", DRIVES)
    assert "arm.urdf" in str(info.value)


def test_kinematic_loop_with_default_drives_is_refused():
    loop = _append(
        '<joint name="back" type="revolute"><parent link="l2"/><child link="l1"/></joint>'
    )
    with pytest.raises(fj.RobotModelError, match="kinematic loop"):
        fj.load_urdf(mutated(loop), default_drives=True)


@pytest.mark.parametrize(
    ("kwargs", "exc", "part"),
    [
        ({"locked_joints": ["elbow"]}, fj.model.UnknownNameError, "'elbow'"),
        ({"locked_joints": ["j1", "j2"]}, fj.RobotModelError, "no moving joint"),
        ({"locked_joints": ["j2"], "lock_configuration": [0.0]}, fj.RobotModelError, "(1,)"),
        ({"drives": Drives.uniform(["j1"], JointDrive(1, 1, 1))}, fj.DriveError, "['j2']"),
        (
            {"drives": Drives.uniform(["j1", "j2", "j9"], JointDrive(1, 1, 1))},
            fj.DriveError,
            "['j9']",
        ),
        ({"drives": {"j1": "soft", "j2": "soft"}}, fj.DriveError, "'soft'"),
    ],
    ids=["lock-unknown", "lock-all", "lock-config-shape", "drive-missing", "drive-extra", "str"],
)
def test_bad_load_options(kwargs, exc, part):
    kwargs = {"drives": DRIVES, **kwargs}
    with pytest.raises(exc) as info:
        fj.load_urdf(ARM_URDF, **kwargs)
    assert part in str(info.value), str(info.value)


@pytest.mark.parametrize(
    ("source", "part"),
    [
        ({}, "'kind'"),
        ({"kind": "iris"}, "'location'"),
        ({"kind": "warp", "location": "x"}, "'warp'"),
    ],
    ids=["empty", "no-location", "unknown-kind"],
)
def test_bad_robot_source(source, part):
    with pytest.raises(fj.RobotModelError) as info:
        fj.model.load_robot(source)
    assert part in str(info.value), str(info.value)


def test_mimic_joint_that_is_locked_is_accepted():
    robot = fj.load_urdf(
        mutated(lambda r: element(r, J2).append(_mimic())),
        Drives.uniform(["j1"], JointDrive(0.1, 0.2, 50.0)),
        locked_joints=["j2"],
    )
    assert robot.joint_names == ("j1",)


def test_point_mass_links_are_accepted():
    def point_masses(root):
        for inertia in root.iter("inertia"):
            for key in ("ixx", "iyy", "izz"):
                inertia.set(key, "0")

    assert fj.load_urdf(mutated(point_masses), DRIVES).n == 2


def test_pinocchio_reason_reaches_the_message():
    # urdfdom prints the reason on C++ stderr; it must be in the exception
    with pytest.raises(fj.RobotModelError) as info:
        fj.load_urdf(mutated(set_attr(J2, "type", "telescopic")), DRIVES)
    assert "has no known type [telescopic]" in str(info.value)


# ---------------------------------------------------------------- drives
def _joint(**entry):
    return {"joints": {"elbow": {"stiffness": 10.0, "inertia": 0.1, **entry}}}


DRIVE_TABLE_CASES = [
    ("nan-stiffness", _joint(stiffness=math.nan), ["elbow", "stiffness", "nan"]),
    ("inf-stiffness", _joint(stiffness=math.inf), ["elbow", "stiffness", "inf"]),
    ("neg-stiffness", _joint(stiffness=-1.0), ["elbow", "stiffness", "-1.0"]),
    ("zero-stiffness", _joint(stiffness=0.0), ["elbow", "stiffness", "0.0"]),
    ("text-stiffness", _joint(stiffness="stiff"), ["elbow", "stiffness", "'stiff'"]),
    ("bool-stiffness", _joint(stiffness=True), ["elbow", "stiffness", "True"]),
    ("list-stiffness", _joint(stiffness=[1, 2]), ["elbow", "stiffness", "[1, 2]"]),
    ("zero-inertia", _joint(inertia=0.0), ["elbow", "inertia", "0.0"]),
    ("neg-inertia", _joint(inertia=-0.1), ["elbow", "inertia", "-0.1"]),
    ("nan-inertia", _joint(inertia=math.nan), ["elbow", "inertia", "nan"]),
    ("neg-damping", _joint(damping=-0.1), ["elbow", "damping", "-0.1"]),
    ("nan-damping", _joint(damping=math.nan), ["elbow", "damping", "nan"]),
    (
        "gear-zero",
        {"joints": {"elbow": {"stiffness": 1.0, "motor_inertia": 1e-5, "gear_ratio": 0}}},
        ["elbow", "gear_ratio", "0"],
    ),
    (
        "gear-negative",
        {"joints": {"elbow": {"stiffness": 1.0, "motor_inertia": 1e-5, "gear_ratio": -50}}},
        ["elbow", "gear_ratio", "-50"],
    ),
    (
        "gear-nan",
        {"joints": {"elbow": {"stiffness": 1.0, "motor_inertia": 1e-5, "gear_ratio": math.nan}}},
        ["elbow", "gear_ratio", "nan"],
    ),
    (
        "gear-text",
        {"joints": {"elbow": {"stiffness": 1.0, "motor_inertia": 1e-5, "gear_ratio": "high"}}},
        ["elbow", "gear_ratio", "'high'"],
    ),
    (
        "motor-inertia-neg",
        {"joints": {"elbow": {"stiffness": 1.0, "motor_inertia": -1e-5, "gear_ratio": 10}}},
        ["elbow", "inertia"],
    ),
    (
        "motor-damping-nan",
        {
            "joints": {
                "elbow": {
                    "stiffness": 1.0,
                    "motor_inertia": 1e-5,
                    "gear_ratio": 10,
                    "motor_damping": math.nan,
                }
            }
        },
        ["elbow", "motor_damping", "nan"],
    ),
    ("unknown-key", _joint(stifness=3.0), ["elbow", "stifness"]),
    ("no-stiffness", {"joints": {"elbow": {"inertia": 0.1}}}, ["elbow", "stiffness"]),
    ("no-inertia", {"joints": {"elbow": {"stiffness": 1.0}}}, ["elbow", "inertia"]),
    (
        "gear-without-motor",
        {"joints": {"elbow": {"stiffness": 1.0, "inertia": 1.0, "gear_ratio": 3}}},
        ["elbow", "gear_ratio"],
    ),
    (
        "motor-without-gear",
        {"joints": {"elbow": {"stiffness": 1.0, "motor_inertia": 1e-5}}},
        ["elbow", "gear_ratio"],
    ),
    ("formula", {"formula": "cubic", **_joint()}, ["'cubic'"]),
    ("no-joints", {"formula": "paper"}, ["[joints.NAME]"]),
    ("entry-not-table", {"joints": {"elbow": 5}}, ["joints.elbow", "table"]),
]


@pytest.mark.parametrize(
    ("data", "parts"), [c[1:] for c in DRIVE_TABLE_CASES], ids=[c[0] for c in DRIVE_TABLE_CASES]
)
def test_bad_drive_table_names_file_joint_and_value(data, parts):
    with pytest.raises(fj.DriveError) as info:
        Drives.from_dict(data, where="arm.drives.toml")
    msg = str(info.value)
    assert "arm.drives.toml" in msg, msg
    for part in parts:
        assert part in msg, (part, msg)


@pytest.mark.parametrize(
    ("content", "part"),
    [("[joints.elbow\nstiffness = 1", "not valid TOML"), (None, "does not exist")],
    ids=["bad-toml", "missing"],
)
def test_bad_sidecar_file(tmp_path, content, part):
    path = tmp_path / "arm.drives.toml"
    if content is not None:
        path.write_text(content)
    with pytest.raises(fj.DriveError) as info:
        Drives.load(path)
    assert part in str(info.value) and "arm.drives.toml" in str(info.value)


@pytest.mark.parametrize(
    ("table", "part"),
    [
        ("[joints.j1]\ninertia = 0.1\nstiffness = 10.0\n", "['j2']"),
        (
            "[joints.j1]\ninertia = 0.1\nstiffness = 10.0\n[joints.j2]\ninertia = 0.1\n"
            "stiffness = 10.0\n[joints.j7]\ninertia = 0.1\nstiffness = 10.0\n",
            "['j7']",
        ),
    ],
    ids=["joint-missing", "joint-unknown"],
)
def test_sidecar_that_does_not_fit_the_urdf(tmp_path, table, part):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(ARM_URDF)
    (tmp_path / "arm.drives.toml").write_text(table)
    with pytest.raises(fj.DriveError) as info:
        fj.load_urdf(urdf)
    msg = str(info.value)
    assert "arm.drives.toml" in msg and part in msg, msg


def test_sidecar_that_is_a_folder(tmp_path):
    with pytest.raises(fj.DriveError, match="cannot be read") as info:
        Drives.load(tmp_path)
    assert str(tmp_path) in str(info.value)


def test_negative_transmission_reduction_names_joint_and_file(tmp_path):
    tr = """<transmission name="t2"><joint name="j2"/><actuator name="m2">
    <mechanicalReduction>-25</mechanicalReduction></actuator></transmission>"""
    import xml.etree.ElementTree as ET

    urdf = tmp_path / "arm.urdf"
    urdf.write_text(mutated(lambda r: r.append(ET.fromstring(tr))))
    (tmp_path / "arm.drives.toml").write_text(
        "[joints.j1]\ninertia = 0.1\nstiffness = 10.0\n"
        "[joints.j2]\nmotor_inertia = 1e-5\nstiffness = 10.0\n"
    )
    with pytest.raises(fj.DriveError) as info:
        fj.load_urdf(urdf)
    msg = str(info.value)
    assert "arm.drives.toml" in msg and "j2" in msg and "-25" in msg and "transmission" in msg


@pytest.mark.parametrize(
    ("make", "part"),
    [
        (lambda: JointDrive("a", 1.0, 1.0), "'a'"),
        (lambda: JointDrive(1.0, -1.0, 1.0), "-1.0"),
        (lambda: JointDrive(1.0, 1.0, math.nan), "nan"),
        (lambda: JointDrive(None, 1.0, 1.0), "None"),
        (lambda: JointDrive.from_motor(1e-5, 0.0, 10.0), "0.0"),
        (lambda: reflect(1.0, -2.0), "-2.0"),
        (lambda: reflect(1.0, 2.0, "square"), "'square'"),
        (lambda: Drives((("j1", JointDrive(1, 1, 1)), ("j1", JointDrive(1, 1, 1)))), "['j1']"),
        (lambda: Drives((("j1", 5.0),)), "'j1'"),
        (lambda: DRIVES["wrist"], "'wrist'"),
        (lambda: Drives.of("abc"), "'abc'"),
        (lambda: Drives.load(None), "None"),
        (lambda: DRIVES.scaled(stiffness="x"), "'x'"),
    ],
    ids=[
        "text",
        "neg-damping",
        "nan-stiffness",
        "none",
        "gear-zero",
        "reflect-neg",
        "formula",
        "duplicate",
        "not-a-drive",
        "unknown-joint",
        "of-text",
        "load-none",
        "scaled-text",
    ],
)
def test_bad_drive_objects(make, part):
    with pytest.raises(fj.DriveError) as info:
        make()
    assert part in str(info.value), str(info.value)
