"""Which drives a loaded robot gets: given ones, a drive table, or the generic ones.

:func:`resolve_drives` is the one rule of :func:`~flexjoint.model.loading.load_urdf` (and so
of every loader and CLI command): drives given in code, else the drive table given
or the sidecar ``<stem>.drives.toml`` beside the URDF, else the generic drives scaled
to the arm (:mod:`flexjoint.model.generic_drives`) -- with an
:class:`~flexjoint.exceptions.AssumptionWarning` unless asked for (``default_drives=True``),
or a :class:`~flexjoint.exceptions.DriveError` with ``default_drives=False``.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from pathlib import Path

import pinocchio as pin

from flexjoint.exceptions import AssumptionWarning, DriveError
from flexjoint.model.drives import Drives, JointDrive
from flexjoint.model.generic_drives import describe, generic_drives

#: Drives as given to the loaders: every joint's drive, one drive for all joints,
#: a mapping joint -> drive, a drive table (TOML) path, or None (sidecar / defaults).
DriveSpec = Drives | JointDrive | Mapping[str, JointDrive] | str | Path | None

#: How to pass drives, for error messages.
DRIVES_HOW = (
    "pass drives=Drives(...), one JointDrive(inertia=..., damping=..., stiffness=...) for "
    "every joint, a mapping {joint: JointDrive}, or the path of a drive table (.drives.toml)"
)


def resolve_drives(
    drives: DriveSpec,
    model: pin.Model,
    sidecar: Path | None,
    gear_ratios: Mapping[str, float | str],
    default_drives: bool | None,
    period: float,
) -> tuple[Drives, str]:
    """The drives and where they come from (``"given"``, ``"table:PATH"``, ``"generic"``)."""
    joint_names = list(model.names[1:])
    if isinstance(drives, Drives):
        return drives, "given"
    if isinstance(drives, JointDrive):
        return Drives.uniform(joint_names, drives), "given"
    if isinstance(drives, Mapping):
        return Drives.of(drives), "given"
    if isinstance(drives, (str, Path)):
        return Drives.load(drives, gear_ratios=gear_ratios), f"table:{Path(drives).resolve()}"
    if drives is not None:
        raise DriveError(f"drives={drives!r} is a {type(drives).__name__}; {DRIVES_HOW}")
    if sidecar is not None and sidecar.exists():
        return Drives.load(sidecar, gear_ratios=gear_ratios), f"table:{sidecar.resolve()}"
    if default_drives is not False:
        generic, notes = generic_drives(model, period)
        if default_drives is None:  # not asked for: say what was assumed
            table = f" and no drive table {str(sidecar)!r}" if sidecar is not None else ""
            warnings.warn(
                f"no drives given{table}: drives are {describe(notes, period)}; pass drives= "
                "or write the drive table to use your own (docs/your_own_arm.md), or "
                "default_drives=True to take these without this warning",
                AssumptionWarning,
                stacklevel=3,
            )
        return generic, "generic"
    where = f" and no drive table {str(sidecar)!r} next to the URDF" if sidecar is not None else ""
    raise DriveError(
        f"no drives given for joints {joint_names}{where}: {DRIVES_HOW}, or "
        "default_drives=True (or None) for generic ones"
    )


__all__ = ["DRIVES_HOW", "DriveSpec", "resolve_drives"]
