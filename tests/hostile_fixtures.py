"""Shared inputs of the hostile-input and property tests: a small arm URDF and its mutations."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

import numpy as np
import pytest

import flexjoint as fj
from flexjoint.loop.runlog import SIGNALS
from flexjoint.model.drives import Drives, JointDrive


def two_link_urdf(
    mass1: str = "1.0",
    mass2: str = "0.5",
    inertial2: bool = True,
    extra: str = "",
    joint_type: str = "revolute",
    name: str = "twolink",
) -> str:
    """A planar two-link arm (joints j1, j2 about z) as URDF text, with parts to vary."""
    inertial = (
        f"""<inertial><origin xyz="0.1 0 0"/><mass value="{mass2}"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"""
        if inertial2
        else ""
    )
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.1 0 0"/><mass value="{mass1}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j2" type="{joint_type}">
    <parent link="l1"/><child link="l2"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <link name="l2">{inertial}</link>
  {extra}
</robot>"""


#: A planar two-link arm with a tool frame (a link on a fixed joint).
ARM_URDF = two_link_urdf(
    name="arm",
    extra="""<joint name="tool_joint" type="fixed">
    <parent link="l2"/><child link="tool"/><origin xyz="0.2 0 0"/>
  </joint>
  <link name="tool"/>""",
)

DRIVES = Drives.uniform(["j1", "j2"], JointDrive(0.1, 0.2, 50.0))


def mutated(change: Callable[[ET.Element], object] | None = None) -> str:
    """:data:`ARM_URDF` with ``change(root)`` applied to its parsed tree."""
    root = ET.fromstring(ARM_URDF)
    if change is not None:
        change(root)
    return ET.tostring(root, encoding="unicode")


def element(root: ET.Element, path: str) -> ET.Element:
    """The element at ``path`` (ElementPath), which must exist."""
    found = root.find(path)
    assert found is not None, path
    return found


def set_attr(path: str, attr: str, value: str) -> Callable[[ET.Element], None]:
    """A mutation setting ``attr`` of the element at ``path``."""
    return lambda root: element(root, path).set(attr, value)


def small_log(N: int = 3, n: int = 2, k: int = 1) -> fj.RunLog:
    """A run log with every signal, one extra and some metadata (random numbers)."""
    rng = np.random.default_rng(1)
    signals = {s: rng.normal(size=(N, k if s in ("lam", "lam_des", "psi") else n)) for s in SIGNALS}
    signals["t"] = np.arange(N) * 1e-3
    return fj.RunLog(signals, {"P_hat": rng.normal(size=(N, 3))}, {"scenario": "tiny"})


def same_log(a: fj.RunLog, b: fj.RunLog) -> bool:
    """True when the two logs hold the same arrays and scenario."""
    return (
        set(a.signals) == set(b.signals)
        and set(a.extras) == set(b.extras)
        and all(np.array_equal(a.signals[s], b.signals[s]) for s in a.signals)
        and all(np.array_equal(a.extras[s], b.extras[s]) for s in a.extras)
        and a.metadata.get("scenario") == b.metadata.get("scenario")
    )


def check(make, exc, *parts):
    """``make()`` raises ``exc`` whose message contains every one of ``parts``."""
    with pytest.raises(exc) as info:
        make()
    msg = str(info.value)
    for part in parts:
        assert part in msg, (part, msg)
    return info.value


#: The IRIS circle radius [m] and a start on it (independent of tests/conftest.py).
RADIUS = 0.3313305483867716
Q_START = np.array([-np.pi / 2, np.pi / 3])


@contextlib.contextmanager
def small_filesystem(folder: Path, size: str = "4m") -> Iterator[Path]:
    """``folder`` as a filesystem of its own of ``size`` (a tmpfs; mounting needs root).

    Without root the folder itself is used (the read-only helper then removes the
    write permission instead, which root would ignore).
    """
    folder.mkdir(parents=True, exist_ok=True)
    mounted = os.geteuid() == 0
    if mounted:
        subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={size},mode=0755", "tmpfs", str(folder)],
            check=True,
            capture_output=True,
        )
    try:
        yield folder
    finally:
        if mounted:
            subprocess.run(["umount", "-l", str(folder)], check=False, capture_output=True)


@contextlib.contextmanager
def read_only_media(folder: Path, files: Iterable[Path]) -> Iterator[Path]:
    """``folder`` holding copies of ``files``, then made read-only (remounted ``ro`` as root)."""
    with small_filesystem(folder, "16m") as fs:
        for f in files:
            shutil.copy2(f, fs / f.name)
        if os.geteuid() == 0:
            subprocess.run(["mount", "-o", "remount,ro", str(fs)], check=True, capture_output=True)
        else:
            fs.chmod(0o555)
        try:
            yield fs
        finally:
            if os.geteuid() != 0:
                fs.chmod(0o755)
