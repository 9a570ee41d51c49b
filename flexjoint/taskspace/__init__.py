"""Task-space references: a tool path on the surface and a force profile -> a joint reference.

``task_space_reference(system, CirclePath(...), ForceProfile.ramp(0, 10, 0.5))``
computes a :class:`~flexjoint.controllers.reference.ConstrainedReference` by
inverse kinematics (pink + Pinocchio), smooths it to C^4 and checks it
(``docs/taskspace.md``).
"""

from flexjoint.taskspace.force import ForceProfile
from flexjoint.taskspace.paths import CirclePath, LinePath, Path, WaypointPath
from flexjoint.taskspace.reference import TaskSpaceReference, task_space_reference

__all__ = [
    "CirclePath",
    "ForceProfile",
    "LinePath",
    "Path",
    "TaskSpaceReference",
    "WaypointPath",
    "task_space_reference",
]
