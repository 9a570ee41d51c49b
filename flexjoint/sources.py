"""Where a robot comes from: its :class:`RobotSource`, the shipped files, its URDF text.

Both :mod:`flexjoint.robot` (a robot's visual geometry) and
:mod:`flexjoint.loading` (building a robot) need to find a robot's URDF from
its source; that lives here, so the dependencies run one way:
``sources <- robot <- loading``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .exceptions import RobotModelError
from .joints import revolute_model
from .validation import pinocchio_stderr


@dataclass(frozen=True)
class RobotSource:
    """How a robot was loaded, so that it can be rebuilt (e.g. for a replay).

    Attributes
    ----------
    kind
        ``"iris"``, ``"example-robot-data"``, ``"urdf-file"`` or ``"urdf-string"``.
    location
        Robot name, URDF path, or the URDF text itself.
    locked_joints
        Joints locked at ``lock_configuration``.
    package_dirs
        Folders searched for ``package://`` meshes.
    lock_configuration
        Full-model configuration (nq,) [rad or m] the locked joints are fixed at
        (empty: neutral).
    """

    kind: str
    location: str
    locked_joints: tuple[str, ...] = ()
    package_dirs: tuple[str, ...] = ()
    lock_configuration: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dictionary."""
        return {
            "kind": self.kind,
            "location": self.location,
            "locked_joints": list(self.locked_joints),
            "package_dirs": list(self.package_dirs),
            "lock_configuration": list(self.lock_configuration),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RobotSource:
        """Inverse of :meth:`to_dict`."""
        try:
            return cls(
                kind=str(data["kind"]),
                location=str(data["location"]),
                locked_joints=tuple(data.get("locked_joints", ())),
                package_dirs=tuple(data.get("package_dirs", ())),
                lock_configuration=tuple(float(x) for x in data.get("lock_configuration", ())),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise RobotModelError(
                f"robot source {data!r} is incomplete or damaged ({type(exc).__name__}: {exc}); "
                "it needs 'kind' and 'location' (as written by RobotSource.to_dict)"
            ) from None


def data_path(name: str) -> Path:
    """Path of a file shipped in flexjoint's ``urdf/`` folder (e.g. ``"iris.urdf"``)."""
    return Path(str(resources.files("flexjoint.data").joinpath(name)))


def example_robot_urdf(name: str) -> tuple[Path, tuple[str, ...]]:
    """URDF path and mesh package folders of an ``example-robot-data`` robot (offline)."""
    import example_robot_data as erd

    loader = erd.robots_loader.ROBOTS.get(name)
    if loader is None:
        known = sorted(erd.robots_loader.ROBOTS)
        raise RobotModelError(f"example-robot-data has no robot {name!r}; known are {known}")
    if not getattr(loader, "urdf_filename", ""):
        raise RobotModelError(f"example-robot-data robot {name!r} has no URDF (SDF only?)")
    root = Path(erd.getModelPath(loader.path))
    urdf = (root / loader.path / loader.urdf_subpath / loader.urdf_filename).resolve()
    return urdf, (str((root / "../..").resolve()), str(root.resolve()))


def urdf_text(source: RobotSource) -> str:
    """The URDF text a robot was loaded from."""
    if source.kind == "iris":
        return data_path("iris.urdf").read_text()
    if source.kind == "example-robot-data":
        return example_robot_urdf(source.location)[0].read_text()
    if source.kind == "urdf-file":
        return Path(source.location).read_text()
    return source.location


def build_visual_model(source: RobotSource) -> pin.GeometryModel:
    """Visual geometry (meshes, shapes) of the robot loaded from ``source``.

    It matches the robot's (reduced) model: joints in ``source.locked_joints`` are
    locked at ``source.lock_configuration`` as when the robot was loaded.
    """
    text = urdf_text(source)
    full = revolute_model(pin.buildModelFromXML(text))  # continuous joints as angles
    dirs = list(source.package_dirs)
    try:
        with pinocchio_stderr() as printed:  # Pinocchio says which mesh on C++ stderr
            geom = pin.buildGeomFromUrdfString(
                full, text, pin.GeometryType.VISUAL, package_dirs=dirs
            )
    except (ValueError, RuntimeError, OSError) as exc:
        said = "".join(f"; {t}" for t in printed if t)
        raise RobotModelError(
            f"the visuals of {source.kind} robot {source.location[:200]!r} cannot be built "
            f"({exc}{said}); meshes are searched in package_dirs={dirs}: fix the mesh paths "
            "in the URDF or pass package_dirs"
        ) from None
    if source.locked_joints:
        ids = [full.getJointId(n) for n in source.locked_joints]
        q_lock = source.lock_configuration
        q_ref = np.array(q_lock) if q_lock else pin.neutral(full)
        _, geom = pin.buildReducedModel(full, geom, ids, q_ref)
    return geom


__all__ = ["RobotSource", "build_visual_model", "data_path", "example_robot_urdf", "urdf_text"]
