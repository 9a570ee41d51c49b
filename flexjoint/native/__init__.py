"""The optional compiled kernels: the plant, its integrator and the controller steps in C++.

``pip install`` builds the extension module ``flexjoint._native_kernels`` against
Pinocchio's C++ headers (the plant, the controller step and the whole-run loop; the
bindings in ``cpp/bindings/``, the C++ core in ``cpp/include/flexjoint/`` and ``cpp/src/``). They
rebuild the link model from a :class:`SystemDescription` (:func:`system_description`), so
they use no Pinocchio library at run time. Each kernel mirrors a Python implementation,
which stays the reference: the tests pin the two together on the same inputs (about 1e-12).

The package has three layers, none of which imports :mod:`flexjoint.system.constrained_robot` or
:mod:`flexjoint.system.sigma` at run time: :mod:`.loader` (which modules import, the
backend choice), :mod:`.codes` (the kernels' enums, read by name) and
:mod:`.description` (the named arrays of a constrained robot).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from flexjoint.native.aligned import aligned
from flexjoint.native.codes import JOINT_KINDS
from flexjoint.native.description import SystemDescription, system_description, unsupported_reason
from flexjoint.native.errors import NativeUnavailableError
from flexjoint.native.loader import (
    BACKENDS,
    available,
    control_module,
    plant_module,
    require_plant_module,
    resolve_backend,
    unavailable_reason,
)

if TYPE_CHECKING:
    from flexjoint.system.constrained_robot import ConstrainedRobot


def native_system(system: ConstrainedRobot, *, align: bool = False) -> Any:
    """A ``_native_kernels.System`` (kinematics (5)-(11), sigma (10)) for ``system``.

    ``align``: build it from :func:`~flexjoint.native.aligned.aligned` (unaligned joints
    about ``z`` of turned frames; the same coordinates, ``D``, ``Psi``, ``J_c`` to
    rounding, the joint frames and inertial parameters differ), as the plant does.

    Raises
    ------
    NativeUnavailableError
        The kernels are not built or do not cover ``system``.
    """
    module = require_plant_module()
    description = system_description(system)
    if align:
        description = aligned(description)
    return module.System(description.to_native(module))


def plant_rigid_args(robot: Any) -> tuple[list[int]]:
    """The native plant's last constructor argument: the flexible joints' indices (n_f,).

    ``robot`` is a :class:`~flexjoint.model.robot.FlexibleJointRobot`; a rigid joint is
    one not listed (docs/rigid_joints.md).
    """
    return ([int(i) for i in robot.flexible_index],)


__all__ = [
    "BACKENDS",
    "JOINT_KINDS",
    "NativeUnavailableError",
    "SystemDescription",
    "available",
    "control_module",
    "native_system",
    "plant_module",
    "plant_rigid_args",
    "resolve_backend",
    "system_description",
    "unavailable_reason",
    "unsupported_reason",
]
