"""flexjoint.model.urdf_content: transmissions as written, and what a load does not use."""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET

import pytest
from third_party import XARM6

import flexjoint as fj
from flexjoint.model.urdf_content import transmission_ratios, unused_content


def test_transmission_values_as_written():
    ratios = transmission_ratios(ET.parse(XARM6).getroot())
    assert ratios["joint1"] == 100.0
    assert ratios["joint2"] == "${reduction} (transmission 'tran2')"


def test_unused_content_in_one_warning():
    root = ET.parse(XARM6).getroot()
    root.append(ET.Element("ros2_control"))
    phrases = unused_content(root, drives_from_table=False)
    assert phrases[0] == "8 <gazebo> elements"
    assert phrases[1] == "1 <ros2_control> element"
    assert phrases[2].startswith("6 <transmission> elements (tran1, tran2")
    assert all("transmission" not in p for p in unused_content(root, drives_from_table=True))
    with pytest.warns(fj.AssumptionWarning) as record:
        fj.load_urdf(XARM6, repair_inertia=True, default_drives=True)
    unused = [str(w.message) for w in record if "not used by flexjoint" in str(w.message)]
    assert len(unused) == 1 and "<gazebo>" in unused[0] and "tran2" in unused[0]


def test_curated_example_robots_load_quietly():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fj.load_example_robot("ur5")  # its gazebo tags and transmissions are not news
