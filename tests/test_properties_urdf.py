"""Random URDF mutations and random drive tables: accepted means physical, else a flexjoint error.

A mutated arm either loads into a robot whose link inertia matrix ``D(q)`` is
symmetric positive definite at random configurations (every body with a
positive mass and a physical inertia), or is refused with a
:class:`~flexjoint.exceptions.FlexJointError` -- never another exception.
"""

import copy
import math
import os
import xml.etree.ElementTree as ET

import numpy as np
from hostile_fixtures import ARM_URDF, DRIVES
from hypothesis import given, settings
from hypothesis import strategies as st

import flexjoint as fj
from flexjoint.model.drives import Drives

#: Under CI the examples are fixed (reproducible runs); elsewhere they vary run to run.
CI = os.environ.get("CI", "").lower() == "true"

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.floats(-1.0, 1.0),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-9, 1e12]),
)
number_text = st.one_of(numbers.map(repr), st.sampled_from(["", "abc", "1 2", "0x10", "  3 "]))
joint_types = st.sampled_from(
    ["revolute", "prismatic", "fixed", "continuous", "floating", "planar", "spherical", "", "REV"]
)


def _mass(root, i, text):
    masses = root.findall(".//mass")
    if masses:
        masses[i % len(masses)].set("value", text)


def _inertia(root, i, key, text):
    inertias = root.findall(".//inertia")
    if inertias:
        inertias[i % len(inertias)].set(key, text)


def _joint_type(root, i, kind):
    joints = root.findall("joint")
    if joints:
        joints[i % len(joints)].set("type", kind)


def _remove(root, i, tag):
    parents = [p for p in root.iter() if p.find(tag) is not None]
    if parents:
        parent = parents[i % len(parents)]
        parent.remove(parent.find(tag))


def _duplicate(root, i, tag):
    items = root.findall(tag)
    if items:
        root.append(copy.deepcopy(items[i % len(items)]))


def _rename(root, i, attr_path, text):
    items = root.findall(attr_path)
    if items:
        items[i % len(items)].set("link", text)


mutation = st.one_of(
    st.tuples(st.just(_mass), st.integers(0, 9), number_text),
    st.tuples(
        st.just(_inertia),
        st.integers(0, 9),
        st.sampled_from(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
        number_text,
    ),
    st.tuples(st.just(_joint_type), st.integers(0, 9), joint_types),
    st.tuples(
        st.just(_remove),
        st.integers(0, 9),
        st.sampled_from(["link", "joint", "inertial", "parent", "child", "axis", "mass", "origin"]),
    ),
    st.tuples(st.just(_duplicate), st.integers(0, 9), st.sampled_from(["link", "joint"])),
    st.tuples(
        st.just(_rename),
        st.integers(0, 9),
        st.sampled_from(["joint/parent", "joint/child"]),
        st.sampled_from(["base", "l1", "l2", "tool", "ghost"]),
    ),
)


def _assert_physical(robot: fj.FlexibleJointRobot) -> None:
    assert robot.n >= 1
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = rng.uniform(-3, 3, robot.n)
        D = robot.mass_matrix(q)
        np.testing.assert_allclose(D, D.T, atol=1e-12)
        eig = np.linalg.eigvalsh(D)  # positive up to rounding (huge mass ratios are legal)
        assert eig[0] > -1e-9 * eig[-1] and eig[-1] > 0, "accepted robot has D(q) not positive"
    for j in range(1, robot.model.njoints):
        inertia = robot.model.inertias[j]
        assert inertia.mass > 0
        eig = np.linalg.eigvalsh(np.asarray(inertia.inertia))
        tol = 1e-9 * max(abs(eig).max(), 1e-12)
        assert eig[0] >= -tol and eig[0] + eig[1] >= eig[2] - tol


@settings(derandomize=CI, max_examples=200, deadline=None)
@given(st.lists(mutation, min_size=1, max_size=3))
def test_mutated_urdf_loads_physical_or_is_refused(mutations):
    root = ET.fromstring(ARM_URDF)
    for change, *args in mutations:
        change(root, *args)
    text = ET.tostring(root, encoding="unicode")
    try:
        robot = fj.load_urdf(text, default_drives=True)
    except fj.FlexJointError as exc:
        assert str(exc)  # a message, never empty
        return
    _assert_physical(robot)


entry_keys = st.sampled_from(
    ["inertia", "damping", "stiffness", "motor_inertia", "motor_damping", "gear_ratio", "spring"]
)
entry_values = st.one_of(numbers, st.integers(-3, 3), st.booleans(), st.text(max_size=4))
joint_names = st.sampled_from(["j1", "j2", "elbow", "wrist_3"])


@settings(derandomize=CI, max_examples=300, deadline=None)
@given(
    table=st.dictionaries(
        joint_names,
        st.one_of(st.dictionaries(entry_keys, entry_values, max_size=5), numbers),
        max_size=3,
    ),
    formula=st.sampled_from(["gamma^2", "paper", "cubic"]),
)
def test_random_drive_tables(table, formula):
    data = {"formula": formula, "joints": table}
    try:
        drives = Drives.from_dict(data, where="random.drives.toml")
    except fj.DriveError as exc:
        msg = str(exc)
        assert "random.drives.toml" in msg
        if table and formula != "cubic" and "joints." in msg:
            assert any(name in msg for name in table)
        return
    assert set(drives.names) == set(table)
    for _, d in drives.joints:
        assert math.isfinite(d.inertia) and d.inertia > 0
        assert math.isfinite(d.damping) and d.damping >= 0
        assert math.isfinite(d.stiffness) and d.stiffness > 0


def test_drive_table_property_sees_valid_tables():
    # the property above must also accept tables: a valid one loads
    good = {
        "joints": {"j1": {"inertia": 0.1, "stiffness": 5.0}, "j2": {"inertia": 1, "stiffness": 2}}
    }
    assert Drives.from_dict(good, where="x").names == ("j1", "j2")
    assert fj.load_urdf(ARM_URDF, DRIVES).n == 2
