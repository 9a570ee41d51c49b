"""The one mesh resolver: where a URDF's ``<mesh filename=...>`` is, for every drawing.

Loading, the live viewer, replays and notebooks all build a robot's geometry through
:func:`resolve_meshes`, which rewrites every mesh filename of the URDF text to an
absolute path before Pinocchio reads it:

- ``package://NAME/REST``: the first existing ``DIR/REST`` where ``DIR`` is, in order,
  the URDF's folder or one of its ancestors named ``NAME`` (or holding a folder
  ``NAME``), a ``ROS_PACKAGE_PATH`` entry that is (or holds) ``NAME``, and a
  ``package_dirs`` entry that is (or holds) ``NAME``;
- ``file://PATH`` and absolute paths: as written;
- relative paths: from the URDF's folder (then each ``package_dirs`` entry).

A mesh found nowhere is replaced by a box of its link's size (the solid box with the
link's mass and principal moments, at its centre of mass; 5 cm without an inertia) and
named in one :class:`~flexjoint.exceptions.AssumptionWarning`: the arm is still drawn.
"""

from __future__ import annotations

import math
import os
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from flexjoint.exceptions import AssumptionWarning, RobotModelError

#: Side of the box drawn for a missing mesh of a link without inertia [m].
MISSING_BOX = 0.05
#: Bounds of the sides of a missing mesh's box [m].
BOX_SIDES = (0.01, 1.0)


def check_package_dirs(package_dirs: object) -> tuple[str, ...]:
    """``package_dirs`` as a tuple of existing folders, or a :class:`RobotModelError` naming it."""
    if isinstance(package_dirs, (str, Path)):
        raise RobotModelError(
            f"package_dirs={str(package_dirs)!r} is one path; give a list of folders, e.g. "
            f"package_dirs=[{str(package_dirs)!r}]"
        )
    try:
        dirs = tuple(str(d) for d in package_dirs)  # type: ignore[attr-defined]
    except TypeError:
        raise RobotModelError(
            f"package_dirs must be a list of folders, got {package_dirs!r}"
        ) from None
    for d in dirs:
        if not Path(d).is_dir():
            raise RobotModelError(
                f"package folder {d!r} is not a folder; give the folder that holds the ROS "
                "package (or the package's own folder)"
            )
    return dirs


def _holders(base: Path, name: str) -> list[Path]:
    """``base`` itself if it is named ``name``, and ``base / name`` if that is a folder."""
    out = [base] if base.name == name else []
    if (base / name).is_dir():
        out.append(base / name)
    return out


def package_roots(name: str, urdf_dir: Path | None, package_dirs: Sequence[str] = ()) -> list[Path]:
    """Folders that may be ROS package ``name``, in the search order of the module docstring."""
    roots: list[Path] = []
    if urdf_dir is not None:
        for folder in (urdf_dir.resolve(), *urdf_dir.resolve().parents):
            roots += _holders(folder, name)
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if entry:
            roots += _holders(Path(entry), name)
    for entry in package_dirs:
        roots += _holders(Path(entry), name)
    return roots


def resolve_mesh(
    filename: str, urdf_dir: Path | None, package_dirs: Sequence[str] = ()
) -> Path | None:
    """The existing file a URDF mesh ``filename`` names, or None (module docstring)."""
    if filename.startswith("package://"):
        name, _, rest = filename[len("package://") :].partition("/")
        candidates = [root / rest for root in package_roots(name, urdf_dir, package_dirs)]
    elif filename.startswith("file://"):
        candidates = [Path(filename[len("file://") :])]
    elif Path(filename).is_absolute():
        candidates = [Path(filename)]
    else:
        bases = ([urdf_dir] if urdf_dir is not None else [Path.cwd()]) + [
            Path(d) for d in package_dirs
        ]
        candidates = [base / filename for base in bases]
    return next((c.resolve() for c in candidates if c.is_file()), None)


def _box_of(link: ET.Element) -> tuple[str, str, str]:
    """``(size, xyz, rpy)`` of the box standing in for a link's missing mesh."""
    inertial = link.find("inertial")
    origin = inertial.find("origin") if inertial is not None else None
    xyz = origin.get("xyz", "0 0 0") if origin is not None else "0 0 0"
    rpy = origin.get("rpy", "0 0 0") if origin is not None else "0 0 0"
    try:
        mass = float(link.find("inertial/mass").get("value", "0"))  # type: ignore[union-attr]
        if not (math.isfinite(mass) and mass > 0):
            raise ValueError(mass)
        el = link.find("inertial/inertia")
        d = np.array([float(el.get(k, "0")) for k in ("ixx", "iyy", "izz")])  # type: ignore[union-attr]
        squares = 6.0 * (d.sum() - 2.0 * d) / mass  # a^2 = 6 (Iyy + Izz - Ixx) / m, ...
        sides = np.sqrt(np.clip(squares, BOX_SIDES[0] ** 2, BOX_SIDES[1] ** 2))
        if not np.all(np.isfinite(sides)):
            raise ValueError(sides)
    except (AttributeError, TypeError, ValueError, ZeroDivisionError):
        sides = np.full(3, MISSING_BOX)
    return " ".join(f"{s:.4g}" for s in sides), xyz, rpy


def resolve_meshes(
    text: str, urdf_dir: Path | None, package_dirs: Sequence[str] = (), where: str = "URDF"
) -> tuple[str, list[str]]:
    """URDF text with every mesh filename absolute, and the meshes that were not found.

    Each missing mesh's ``<visual>``/``<collision>`` becomes a box (module docstring);
    the missing ones are named in one :class:`AssumptionWarning` (``where`` names the URDF).
    Text without meshes is returned as it is.
    """
    if "<mesh" not in text:
        return text, []
    root = ET.fromstring(text)
    missing: list[str] = []
    for link in root.iter("link"):
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                mesh = element.find("geometry/mesh")
                if mesh is None:
                    continue
                filename = mesh.get("filename", "")
                found = resolve_mesh(filename, urdf_dir, package_dirs)
                if found is not None:
                    mesh.set("filename", str(found))
                    continue
                if filename not in missing:
                    missing.append(filename)
                geometry = element.find("geometry")
                assert geometry is not None
                geometry.remove(mesh)
                size, xyz, rpy = _box_of(link)
                ET.SubElement(geometry, "box", size=size)
                for old in element.findall("origin"):
                    element.remove(old)
                ET.SubElement(element, "origin", xyz=xyz, rpy=rpy)
    if missing:
        searched = (
            f"the URDF's folder {str(urdf_dir)!r} and its ancestors"
            if urdf_dir
            else "the current folder"
        )
        warnings.warn(
            f"{where}: meshes not found, drawn as boxes of their links' size: "
            f"{', '.join(repr(m) for m in missing)} (searched {searched}, ROS_PACKAGE_PATH "
            f"and package_dirs={list(package_dirs)}); pass package_dirs= (CLI: --package-dirs) "
            "with the folder holding them",
            AssumptionWarning,
            stacklevel=3,
        )
    return ET.tostring(root, encoding="unicode"), missing


__all__ = [
    "BOX_SIDES",
    "MISSING_BOX",
    "check_package_dirs",
    "package_roots",
    "resolve_mesh",
    "resolve_meshes",
]
