"""The codes of the compiled kernels, read by name from the modules (defined once, in C++).

``system.hpp`` defines ``JointKind`` and ``Status``, ``control_laws.hpp`` defines
``MotionKind``, ``TorqueLaw`` and ``Derivatives`` (all bound in
``flexjoint._native_kernels``). Python holds
only their *names*: the map from Pinocchio's joint shortnames to ``JointKind`` names, and
the names that stages put in :class:`~flexjoint.controllers.stages.NativeSpec`. Without the
kernels nothing here is looked up.
"""

from __future__ import annotations

import functools
from typing import Any

from flexjoint.native.errors import NativeUnavailableError
from flexjoint.native.loader import require_control_module, require_plant_module

#: Pinocchio joint shortnames the kernels rebuild -> their ``JointKind`` member names.
JOINT_KINDS: dict[str, str] = {
    "JointModelRX": "RX",
    "JointModelRY": "RY",
    "JointModelRZ": "RZ",
    "JointModelRevoluteUnaligned": "RU",
    "JointModelPX": "PX",
    "JointModelPY": "PY",
    "JointModelPZ": "PZ",
    "JointModelPrismaticUnaligned": "PU",
}
#: ``JointKind`` names whose axis the description carries.
UNALIGNED: tuple[str, ...] = ("RU", "PU")
#: ``Status`` names Python reads (system.hpp).
STATUSES: tuple[str, ...] = ("OK", "SINGULAR", "UNREACHABLE")
#: Enum of each module that Python reads, by the module's loader.
ENUMS: dict[str, str] = {
    "JointKind": "plant",
    "Status": "plant",
    "MotionKind": "control",
    "TorqueLaw": "control",
    "Derivatives": "control",
}


@functools.cache
def member(enum: str, name: str) -> Any:
    """The member ``name`` of the kernels' enum ``enum`` (e.g. ``member("MotionKind", "KNOWN")``).

    Raises
    ------
    NativeUnavailableError
        The module is not built, or it has no such member (C++ and Python disagree:
        rebuild the kernels with ``pip install -e .``).
    """
    if enum not in ENUMS:
        raise NativeUnavailableError(f"unknown kernel enum {enum!r}; use one of {list(ENUMS)}")
    module = require_plant_module() if ENUMS[enum] == "plant" else require_control_module()
    members = getattr(module, enum).__members__
    if name not in members:
        raise NativeUnavailableError(
            f"the compiled kernels have no {enum}.{name} (they know {list(members)}); "
            "rebuild them with pip install -e ."
        )
    return members[name]


def code(enum: str, name: str) -> int:
    """The integer value of :func:`member` (for arrays such as ``joint_kinds``)."""
    return int(member(enum, name))


__all__ = ["ENUMS", "JOINT_KINDS", "STATUSES", "UNALIGNED", "code", "member"]
