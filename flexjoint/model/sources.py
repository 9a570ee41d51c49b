"""Where a robot comes from: its :class:`RobotSource`, the shipped files, its URDF text.

Both :mod:`flexjoint.model.robot` (a robot's visual geometry) and
:mod:`flexjoint.model.loading` (building a robot) need to find a robot's URDF from
its source; that lives here, so the dependencies run one way:
``sources <- robot <- loading``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import RobotModelError
from flexjoint.model.joints import reduced_model, revolute_model
from flexjoint.model.validation import pinocchio_stderr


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
    repair_inertia
        Whether unphysical link inertias were replaced by the nearest physical ones.
    drives_origin
        Where the drives came from: ``"given"`` (in code), ``"table:PATH"`` (a drive
        table or sidecar), ``"generic"`` (:mod:`flexjoint.model.generic_drives`); empty if
        not recorded.
    drives_period
        The control period [s] generic drives were scaled for.
    """

    kind: str
    location: str
    locked_joints: tuple[str, ...] = ()
    package_dirs: tuple[str, ...] = ()
    lock_configuration: tuple[float, ...] = ()
    repair_inertia: bool = False
    drives_origin: str = ""
    drives_period: float = 1e-3

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dictionary."""
        return {
            "kind": self.kind,
            "location": self.location,
            "locked_joints": list(self.locked_joints),
            "package_dirs": list(self.package_dirs),
            "lock_configuration": list(self.lock_configuration),
            "repair_inertia": self.repair_inertia,
            "drives_origin": self.drives_origin,
            "drives_period": self.drives_period,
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
                repair_inertia=bool(data.get("repair_inertia", False)),
                drives_origin=str(data.get("drives_origin", "")),
                drives_period=float(data.get("drives_period", 1e-3)),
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


def urdf_folder(source: RobotSource) -> Path | None:
    """The folder of the URDF a robot was loaded from (None for URDF text)."""
    if source.kind == "iris":
        return data_path("iris.urdf").parent
    if source.kind == "example-robot-data":
        return example_robot_urdf(source.location)[0].parent
    if source.kind == "urdf-file":
        return Path(source.location).parent
    return None


def build_visual_model(
    source: RobotSource, package_dirs: Sequence[str] = (), kind: str = "visual"
) -> pin.GeometryModel:
    """Visual (or ``kind="collision"``) geometry of the robot loaded from ``source``.

    Meshes are found by :func:`flexjoint.model.mesh_paths.resolve_meshes` (the URDF's
    folder and its ancestors, ``ROS_PACKAGE_PATH``, then ``source.package_dirs`` and
    ``package_dirs``); a missing one is drawn as a box, with a warning. The geometry
    matches the robot's (reduced) model: joints in ``source.locked_joints`` are
    locked at ``source.lock_configuration`` as when the robot was loaded.
    """
    from flexjoint.model.mesh_paths import resolve_meshes

    text = urdf_text(source)
    full = revolute_model(pin.buildModelFromXML(text))  # continuous joints as angles
    dirs = [*source.package_dirs, *package_dirs]
    name = "a URDF string" if source.kind == "urdf-string" else repr(source.location)
    where = f"the {kind} meshes of {source.kind} robot {name}"
    resolved, _ = resolve_meshes(text, urdf_folder(source), dirs, where)
    geometry_type = pin.GeometryType.COLLISION if kind == "collision" else pin.GeometryType.VISUAL
    try:
        with pinocchio_stderr() as printed:  # Pinocchio says which mesh on C++ stderr
            geom = pin.buildGeomFromUrdfString(full, resolved, geometry_type, package_dirs=dirs)
    except (ValueError, RuntimeError, OSError) as exc:
        said = "".join(f"; {t}" for t in printed if t)
        raise RobotModelError(
            f"{where} cannot be built ({exc}{said}); fix the mesh files or their paths in the URDF"
        ) from None
    if source.locked_joints:
        ids = [full.getJointId(n) for n in source.locked_joints]
        q_lock = source.lock_configuration
        q_ref = np.array(q_lock) if q_lock else pin.neutral(full)
        _, geom = reduced_model(full, ids, q_ref, geom)
    return geom


@lru_cache(maxsize=16)
def _source_frames(source: RobotSource) -> frozenset[tuple[str, str]]:
    """``(frame name, parent joint name)`` of every frame the source's model has."""
    full = revolute_model(pin.buildModelFromXML(urdf_text(source)))
    model = full
    if source.locked_joints:  # as build_visual_model and the loader lock them
        ids = [full.getJointId(n) for n in source.locked_joints]
        q_lock = source.lock_configuration
        q_ref = np.array(q_lock) if q_lock else pin.neutral(full)
        model = reduced_model(full, ids, q_ref)
    return frozenset((f.name, model.names[f.parentJoint]) for f in model.frames)


def added_frames(model: pin.Model, source: RobotSource | None) -> list[dict[str, Any]]:
    """Frames of ``model`` that its source does not define (added in code, e.g. a contact point).

    Each is a JSON-ready dictionary: ``name``, ``parent_joint`` and ``parent_frame``
    (names), ``placement`` (4, 4) in the parent joint's frame [m], ``type`` (a
    ``pin.FrameType`` name). A run log records them (metadata ``"added_frames"``)
    so that a replay can re-add them with :func:`add_frames`. Empty without a source.
    """
    if source is None or source.kind == "unknown":
        return []
    try:
        known = _source_frames(source)
    except (ValueError, RuntimeError, OSError):
        return []  # the source cannot be read here; a replay will say so
    return [
        {
            "name": f.name,
            "parent_joint": model.names[f.parentJoint],
            "parent_frame": model.frames[f.parentFrame].name,
            "placement": f.placement.homogeneous.tolist(),
            "type": str(f.type.name),
        }
        for f in model.frames
        if (f.name, model.names[f.parentJoint]) not in known
    ]


def add_frames(model: pin.Model, frames: Any) -> int:
    """Add the frames recorded by :func:`added_frames` that ``model`` lacks; returns how many.

    Raises
    ------
    RobotModelError
        A record is damaged, or names a parent joint the model does not have.
    """
    count = 0
    for record in frames or ():
        try:
            name, joint = str(record["name"]), str(record["parent_joint"])
            M = np.asarray(record["placement"], dtype=float).reshape(4, 4)
            kind = getattr(pin.FrameType, str(record.get("type", "OP_FRAME")))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise RobotModelError(
                f"added frame record {record!r} is damaged ({type(exc).__name__}: {exc}); it "
                "needs name, parent_joint, placement (4 x 4) and type, as added_frames writes"
            ) from None
        if not model.existJointName(joint):
            raise RobotModelError(
                f"frame {name!r} was added on joint {joint!r}, which this robot does not have; "
                f"its joints are {list(model.names)[1:]}"
            )
        jid = model.getJointId(joint)
        if any(f.name == name and f.parentJoint == jid for f in model.frames):
            continue
        parent = str(record.get("parent_frame", ""))
        fid = model.getFrameId(parent) if parent and model.existFrame(parent) else 0
        model.addFrame(pin.Frame(name, jid, fid, pin.SE3(M[:3, :3], M[:3, 3]), kind))
        count += 1
    return count


__all__ = [
    "RobotSource",
    "add_frames",
    "added_frames",
    "build_visual_model",
    "data_path",
    "example_robot_urdf",
    "urdf_folder",
    "urdf_text",
]
