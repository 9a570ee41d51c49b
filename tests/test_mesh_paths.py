"""flexjoint.model.mesh_paths: one resolver for every drawing, and a missing mesh drawn as a box."""

from __future__ import annotations

import shutil
import warnings

import coal
import pytest
from third_party import IIWA, XARM6, XARM6_PACKAGE

import flexjoint as fj
from flexjoint.model.mesh_paths import (
    check_package_dirs,
    package_roots,
    resolve_mesh,
    resolve_meshes,
)
from flexjoint.model.sources import build_visual_model


def _robot(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fj.AssumptionWarning)
        return fj.load_urdf(path, default_drives=True, **kwargs)


def test_relative_to_the_urdf_folder_from_anywhere(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # not the URDF's folder
    assert resolve_mesh("meshes/link_0.obj", IIWA.parent) == (IIWA.parent / "meshes/link_0.obj")
    geom = build_visual_model(_robot(IIWA).source)  # type: ignore[arg-type]
    assert geom.ngeoms == 8
    assert all(isinstance(o.geometry, coal.BVHModelBase) for o in geom.geometryObjects)


def test_package_found_from_the_urdf_folder_and_its_ancestors(monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    assert package_roots("xarm_description", XARM6.parent)[0] == XARM6_PACKAGE.resolve()
    found = resolve_mesh("package://xarm_description/meshes/xarm6/visual/link1.stl", XARM6.parent)
    assert found == (XARM6_PACKAGE / "meshes/xarm6/visual/link1.stl").resolve()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing missing: no warning
        geom = build_visual_model(_robot(XARM6, repair_inertia=True).source)  # type: ignore[arg-type]
    assert geom.ngeoms == 7


def test_ros_package_path_then_package_dirs(tmp_path, monkeypatch):
    moved = tmp_path / "elsewhere"
    shutil.copytree(XARM6_PACKAGE.parent, moved)
    urdf = tmp_path / "xarm6.urdf"  # the URDF alone, away from its package
    urdf.write_text(XARM6.read_text())
    mesh = "package://xarm_description/meshes/xarm6/visual/base.stl"
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    assert resolve_mesh(mesh, urdf.parent) is None
    assert resolve_mesh(mesh, urdf.parent, [str(moved)]) is not None  # holds the package
    assert resolve_mesh(mesh, urdf.parent, [str(moved / "xarm_description")]) is not None  # is it
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(moved))
    assert (
        resolve_mesh(mesh, urdf.parent)
        == (moved / "xarm_description/meshes/xarm6/visual/base.stl").resolve()
    )


def test_a_missing_mesh_is_a_box_and_one_warning(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    urdf = tmp_path / "model.urdf"
    urdf.write_text(IIWA.read_text())
    (tmp_path / "meshes").mkdir()
    for f in (IIWA.parent / "meshes").iterdir():
        if f.name != "link_3.obj":
            shutil.copy(f, tmp_path / "meshes" / f.name)
    with pytest.warns(fj.AssumptionWarning) as record:
        geom = build_visual_model(_robot(urdf).source)  # type: ignore[arg-type]
    said = [str(w.message) for w in record if "meshes not found" in str(w.message)]
    assert len(said) == 1 and "'meshes/link_3.obj'" in said[0] and "--package-dirs" in said[0]
    boxes = [o for o in geom.geometryObjects if isinstance(o.geometry, coal.Box)]
    assert len(boxes) == 1 and boxes[0].name.startswith("lbr_iiwa_link_3")
    # the box has the link's size: link 3 (3 kg, 0.08/0.075/0.01 kg m^2) is ~0.4 m long
    sides = 2 * boxes[0].geometry.halfSide
    assert 0.3 < max(sides) < 0.6 and min(sides) > 0.01
    with pytest.warns(fj.AssumptionWarning, match="searched the current folder"):
        text, missing = resolve_meshes(urdf.read_text(), None, ())
    assert len(missing) == 16 and "<mesh" not in text  # text without a folder: all missing


def test_package_dirs_are_checked(tmp_path):
    with pytest.raises(fj.RobotModelError, match="one path; give a list"):
        check_package_dirs(str(tmp_path))
    with pytest.raises(fj.RobotModelError, match="'/no/such/dir' is not a folder"):
        check_package_dirs(["/no/such/dir"])
    assert check_package_dirs([tmp_path]) == (str(tmp_path),)
