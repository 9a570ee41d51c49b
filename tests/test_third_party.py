"""The third-party-shaped URDFs (tests/third_party.py) as a new user meets them."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
from third_party import IIWA, XARM6, XARM6_BAD_LINKS, XARM6_PACKAGE


def _principal(link: ET.Element) -> np.ndarray:
    el = link.find("inertial/inertia")
    assert el is not None
    v = {k: float(el.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    inertia = np.array(
        [
            [v["ixx"], v["ixy"], v["ixz"]],
            [v["ixy"], v["iyy"], v["iyz"]],
            [v["ixz"], v["iyz"], v["izz"]],
        ]
    )
    return np.linalg.eigvalsh(inertia)


def _violates_triangle(moments: np.ndarray) -> bool:
    return bool(moments[0] + moments[1] < moments[2])


def test_fixtures_have_the_published_shape():
    iiwa = ET.parse(IIWA).getroot()
    meshes = [m.get("filename", "") for m in iiwa.iter("mesh")]
    assert meshes and all(m.startswith("meshes/") for m in meshes)
    assert all((IIWA.parent / m).is_file() for m in meshes)
    assert not IIWA.with_name("model.drives.toml").exists()

    xarm = ET.parse(XARM6).getroot()
    assert (XARM6_PACKAGE / "package.xml").is_file()
    meshes = [m.get("filename", "") for m in xarm.iter("mesh")]
    assert meshes and all(m.startswith("package://xarm_description/") for m in meshes)
    assert all((XARM6_PACKAGE / m.split("/", 3)[3]).is_file() for m in meshes)
    reductions = [t.findtext("actuator/mechanicalReduction") for t in xarm.iter("transmission")]
    assert len(reductions) == 6 and "${reduction}" in reductions
    assert xarm.find("gazebo") is not None
    assert not XARM6.with_name("xarm6.drives.toml").exists()
    with_inertia = [link for link in xarm.iter("link") if link.find("inertial/inertia") is not None]
    bad = [link.get("name") for link in with_inertia if _violates_triangle(_principal(link))]
    assert tuple(bad) == XARM6_BAD_LINKS
    sizes = [p.stat().st_size for p in XARM6_PACKAGE.rglob("*.stl")]
    assert sizes and max(sizes) < 10_000  # small stand-ins, not the vendor's meshes
