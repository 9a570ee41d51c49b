"""Load robots: URDF files or strings, example-robot-data arms, the IRIS arm.

URDF text is checked before Pinocchio sees it (well-formed XML, positive link
masses) so that errors are readable; Pinocchio's own ``ValueError`` is turned
into a :class:`~flexjoint.exceptions.RobotModelError`; every physical violation
of the masses and inertias comes in one error, or is repaired with
``repair_inertia=True`` (:mod:`flexjoint.model.inertia`). Drives come from ``drives=``,
from a sidecar ``<urdf stem>.drives.toml`` next to the URDF, or (for arms without
either) from the generic drives scaled to the arm (:mod:`flexjoint.model.generic_drives`),
with an :class:`~flexjoint.exceptions.AssumptionWarning` saying so. URDF content a
load does not use never refuses it (:mod:`flexjoint.model.urdf_content`). Continuous
joints become revolute joints whose coordinate is the angle
(:func:`~flexjoint.model.joints.revolute_model`) before any joint is locked;
example-robot-data grippers are locked by default (:mod:`flexjoint.model.example_robots`,
docs/arms_loading.md).
"""

from __future__ import annotations

import io
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import AssumptionWarning, DriveError, RobotModelError
from flexjoint.model.drive_choice import DriveSpec, resolve_drives
from flexjoint.model.drives import Drives
from flexjoint.model.errors import UnknownNameError
from flexjoint.model.example_robots import DEFAULT_LOCKS, default_locks
from flexjoint.model.generic_drives import DEFAULT_PERIOD
from flexjoint.model.inertia import InertiaRepair
from flexjoint.model.joints import reduced_model, revolute_model
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.model.sources import RobotSource, data_path, example_robot_urdf
from flexjoint.model.urdf_content import transmission_ratios, unused_content, warn_unused
from flexjoint.model.validation import check_model, check_urdf_tree, pinocchio_stderr


def _yourdfpy_errors(text: str) -> list[str]:
    """Readable validation errors from yourdfpy (empty if it finds none or fails)."""
    try:
        import yourdfpy

        urdf = yourdfpy.URDF.load(
            io.BytesIO(text.encode()),
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
        )
        urdf.validate()
        return [str(e) for e in urdf.errors]
    except Exception:  # yourdfpy only adds detail; Pinocchio decides
        return []


def _parse_urdf(text: str, where: str) -> ET.Element:
    """The ``<robot>`` element of URDF text, or a :class:`RobotModelError` saying why not."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RobotModelError(f"{where} is not well-formed XML ({exc}); fix the URDF") from None
    if root.tag != "robot":
        raise RobotModelError(f"{where}: the root element is <{root.tag}>, a URDF needs <robot>")
    return root


def _check_urdf_text(
    root: ET.Element, where: str, locked: Sequence[str], repair_inertia: bool
) -> list[InertiaRepair]:
    """Check the tree and link masses (repairing inertias on request); return the repairs."""
    repairs = check_urdf_tree(root, where, locked, repair_inertia)  # loops, mimic, inertias
    for link in root.findall("link"):
        mass = link.find("inertial/mass")
        if mass is None:
            continue
        try:
            value = float(mass.get("value", "nan"))
        except ValueError:
            value = float("nan")
        if not value >= 0:  # zero is checked per moving body, once links are merged
            raise RobotModelError(
                f"{where}: link {link.get('name')!r} has mass {mass.get('value')!r}; "
                "masses must be >= 0 and every moving body needs a positive total mass"
            )
    return repairs


def _lock(
    model: pin.Model, locked: Sequence[str], q_lock: np.ndarray | None
) -> tuple[pin.Model, np.ndarray]:
    if not locked:
        return model, np.zeros(0)
    ids = []
    for name in locked:
        if not model.existJointName(name):
            raise UnknownNameError(
                f"cannot lock joint {name!r}: it does not exist; joints are {list(model.names[1:])}"
            )
        ids.append(model.getJointId(name))
    q_ref = pin.neutral(model) if q_lock is None else np.asarray(q_lock, dtype=float)
    if q_ref.shape != (model.nq,):
        raise RobotModelError(
            f"lock_configuration must have shape ({model.nq},) for the full model, "
            f"got {q_ref.shape}"
        )
    return reduced_model(model, ids, q_ref), q_ref


def load_urdf(
    urdf: str | Path,
    drives: DriveSpec = None,
    *,
    locked_joints: Sequence[str] = (),
    lock_configuration: np.ndarray | None = None,
    package_dirs: Sequence[str] = (),
    default_drives: bool | None = None,
    name: str | None = None,
    repair_inertia: bool = False,
    period: float = DEFAULT_PERIOD,
) -> FlexibleJointRobot:
    """Load a URDF (a path, or the URDF text itself) into a flexible-joint robot.

    Parameters
    ----------
    urdf
        Path to a ``.urdf`` file, or a string holding URDF XML.
    drives
        :class:`Drives`, one :class:`JointDrive` for every joint, a
        ``{joint: JointDrive}`` mapping, or a drive table path. ``None`` looks
        for ``<stem>.drives.toml`` next to the file.
    locked_joints
        Joints to remove, fixed at ``lock_configuration`` (the q of every joint
        of the URDF, continuous joints as angles [rad]; neutral if None).
    package_dirs
        Folders searched for ``package://`` meshes (visuals only), after the URDF's
        folder and its ancestors and ``ROS_PACKAGE_PATH`` (:mod:`flexjoint.model.mesh_paths`).
    default_drives
        When no drives are given and there is no sidecar: ``None`` (default) uses
        the generic drives scaled to the arm
        (:func:`~flexjoint.model.generic_drives.generic_drives`)
        and says so in an :class:`~flexjoint.exceptions.AssumptionWarning`; ``True``
        the same without the warning; ``False`` refuses (a :class:`DriveError`).
    name
        Display name (default: the URDF's robot name).
    repair_inertia
        Replace each link inertia that no body can have by the nearest physical one
        (:func:`~flexjoint.model.inertia.nearest_physical_inertia`), with an
        :class:`~flexjoint.exceptions.AssumptionWarning` saying per link how far it
        moved; without it every violation is refused in one :class:`RobotModelError`.
    period
        The control period [s] the generic drives' spring modes are kept below the
        Nyquist rate of (only for generic drives).

    Warns
    -----
    AssumptionWarning
        Generic drives (unless ``default_drives=True``), repaired inertias, and URDF
        content this load does not use (transmissions without a drive table,
        ``<gazebo>``, unknown tags), each in one warning.
    """
    text: str
    path: Path | None = None
    if isinstance(urdf, str) and not urdf.strip():
        raise RobotModelError("the URDF is an empty string; give a .urdf path or the URDF text")
    if isinstance(urdf, Path) or (isinstance(urdf, str) and "<" not in urdf):
        path = Path(urdf)
        if not path.is_file():
            what = "is a folder, not a file" if path.is_dir() else "does not exist"
            raise RobotModelError(f"URDF file {str(path)!r} {what}")
        try:
            text = path.read_text()
        except (OSError, UnicodeError) as exc:
            raise RobotModelError(f"URDF file {str(path)!r} cannot be read: {exc}") from None
        where = f"URDF file {str(path)!r}"
    else:
        text = str(urdf)
        where = "URDF string"
    root = _parse_urdf(text, where)
    repairs = _check_urdf_text(root, where, locked_joints, repair_inertia)
    built_text = ET.tostring(root, encoding="unicode") if repairs else text
    if repairs:
        warnings.warn(
            f"{where}: inertias repaired (nearest physical tensor, Frobenius norm): "
            + "; ".join(r.describe() for r in repairs),
            AssumptionWarning,
            stacklevel=2,
        )
    try:
        with pinocchio_stderr() as printed:  # Pinocchio's reason is on C++ stderr
            model = pin.buildModelFromXML(built_text)
    except (ValueError, RuntimeError) as exc:
        details = [t for t in printed if t] + _yourdfpy_errors(built_text)
        hint = f" ({'; '.join(details)})" if details else ""
        raise RobotModelError(
            f"{where}: Pinocchio cannot build it: {exc}{hint}; fix the URDF"
        ) from None
    said = " ".join((printed[0] if printed else "").split())
    if "Error:" in said:  # urdfdom skipped an element it could not parse and went on
        raise RobotModelError(f"{where}: Pinocchio's URDF parser reports: {said}; fix the URDF")
    model = revolute_model(model)  # continuous joints: their angle is the coordinate
    model, q_ref = _lock(model, locked_joints, lock_configuration)
    check_model(model, where)
    sidecar = path.with_name(path.stem + ".drives.toml") if path is not None else None
    ratios = transmission_ratios(root)
    resolved, origin = resolve_drives(drives, model, sidecar, ratios, default_drives, period)
    warn_unused(where, unused_content(root, drives_from_table=origin.startswith("table:")))
    source = RobotSource(
        kind="urdf-file" if path is not None else "urdf-string",
        location=str(path.resolve()) if path is not None else text,
        locked_joints=tuple(locked_joints),
        package_dirs=tuple(package_dirs),
        lock_configuration=tuple(float(x) for x in q_ref),
        repair_inertia=bool(repairs),
        drives_origin=origin,
        drives_period=float(period),
    )
    try:
        return FlexibleJointRobot(
            model, resolved, name=name or str(root.get("name", "robot")), source=source
        )
    except DriveError as exc:  # joints missing from, or unknown to, a drive file: name it
        table = drives if isinstance(drives, (str, Path)) else sidecar if drives is None else None
        if table is None or not Path(table).exists():
            raise
        raise DriveError(f"drive sidecar file {str(table)!r} does not fit {where}: {exc}") from None


def load_iris(formula: str = "paper") -> FlexibleJointRobot:
    """The IRIS two-link arm of the paper's Section 4 (``urdf/iris.urdf`` + sidecar).

    Parameters
    ----------
    formula
        Reflected-inertia formula for the drives: ``"paper"`` (default, the
        paper's ``gamma (gamma + 1) J_m``) or ``"gamma^2"``.
    """
    import tomllib

    sidecar = data_path("iris.drives.toml")
    data = tomllib.loads(sidecar.read_text())
    data["formula"] = formula
    drives = Drives.from_dict(data, where=str(sidecar))
    robot = load_urdf(data_path("iris.urdf"), drives, name="iris")
    robot.source = RobotSource(kind="iris", location=formula, drives_origin=f"table:{sidecar}")
    return robot


#: Joints locked by default per robot (the old name of
#: :data:`flexjoint.model.example_robots.DEFAULT_LOCKS`).
EXAMPLE_ROBOT_LOCKS = DEFAULT_LOCKS


def _example_locks(
    name: str,
    locked_joints: Sequence[str] | None,
    lock: Sequence[str],
    unlock: Sequence[str],
) -> tuple[str, ...]:
    """The joints to lock: the defaults (or ``locked_joints``), plus ``lock``, less ``unlock``."""
    for what, value in (("lock", lock), ("unlock", unlock), ("locked_joints", locked_joints)):
        if isinstance(value, str):
            raise UnknownNameError(
                f"{what}={value!r} is one string; give a list of joint names, e.g. "
                f"{what}=[{value!r}]"
            )
    base = default_locks(name) if locked_joints is None else tuple(locked_joints)
    not_locked = [j for j in unlock if j not in base]
    if not_locked:
        raise UnknownNameError(
            f"cannot unlock {not_locked} on {name!r}: they are not locked; the joints locked "
            f"are {list(base)} (defaults of {name!r}: {list(default_locks(name))})"
        )
    return tuple(j for j in (*base, *lock) if j not in unlock)


def load_example_robot(
    name: str,
    drives: DriveSpec = None,
    *,
    lock: Sequence[str] = (),
    unlock: Sequence[str] = (),
    locked_joints: Sequence[str] | None = None,
    lock_configuration: np.ndarray | None = None,
) -> FlexibleJointRobot:
    """Load an arm from ``example-robot-data`` by name (offline).

    Gripper and finger joints are locked by default (the list per robot is
    :data:`flexjoint.model.example_robots.DEFAULT_LOCKS`, docs/arms_loading.md);
    continuous joints become revolute joints without a limit.

    Parameters
    ----------
    name
        e.g. ``"panda"``, ``"ur5"``, ``"kinova"``, ``"talos_arm"``
        (:data:`flexjoint.model.example_robots.SERIAL_ARMS` lists the serial arms).
    drives
        As for :func:`load_urdf`: :class:`Drives`, one :class:`JointDrive` for
        every joint, a ``{joint: JointDrive}`` mapping or a drive table path;
        ``None`` gives :func:`~flexjoint.model.robot.default_drive` on every joint.
    lock
        Joints to lock besides the defaults.
    unlock
        Default-locked joints to keep moving (a mimic joint cannot move on its
        own: unlock the joint it mimics and lock the mimic, or keep both locked).
    locked_joints
        Replaces the default list (``lock`` and ``unlock`` then apply to it).
    lock_configuration
        Configuration of all the URDF's joints (continuous ones as angles [rad])
        the locked joints are fixed at (neutral if None).
    """
    urdf_path, package_dirs = example_robot_urdf(name)
    locks = _example_locks(name, locked_joints, lock, unlock)
    with warnings.catch_warnings():  # a curated file: its gazebo tags are not news
        warnings.filterwarnings("ignore", "URDF file .* not used by flexjoint", AssumptionWarning)
        robot = load_urdf(
            urdf_path,
            drives,
            locked_joints=locks,
            lock_configuration=lock_configuration,
            package_dirs=package_dirs,
            default_drives=drives is None,
            name=name,
        )
    assert robot.source is not None
    robot.source = replace(
        robot.source,
        kind="example-robot-data",
        location=name,
        locked_joints=locks,
        package_dirs=package_dirs,
    )
    return robot


def load_robot(
    source: RobotSource | Mapping[str, Any], drives: DriveSpec = None
) -> FlexibleJointRobot:
    """Rebuild a robot from a :class:`RobotSource` (or its dictionary form)."""
    src = source if isinstance(source, RobotSource) else RobotSource.from_dict(source)
    q_lock = np.array(src.lock_configuration) if src.lock_configuration else None
    if src.kind == "iris":
        return load_iris(src.location or "paper")
    if src.kind == "example-robot-data":
        return load_example_robot(
            src.location, drives, locked_joints=src.locked_joints, lock_configuration=q_lock
        )
    if src.kind in ("urdf-file", "urdf-string"):
        return load_urdf(
            src.location,
            drives,
            locked_joints=src.locked_joints,
            lock_configuration=q_lock,
            package_dirs=src.package_dirs,
            default_drives=drives is None,
            repair_inertia=src.repair_inertia,
            period=src.drives_period,
        )
    raise RobotModelError(f"unknown robot source kind {src.kind!r}")


__all__ = [
    "data_path",
    "example_robot_urdf",
    "load_example_robot",
    "load_iris",
    "load_robot",
    "load_urdf",
]
