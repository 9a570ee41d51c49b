"""The robot layer: a Pinocchio link model plus the drives of its joints.

* :mod:`.robot` -- :class:`FlexibleJointRobot` (``pin.Model`` + drives ``I_m``, ``B_m``, ``K_s``);
* :mod:`.drives`, :mod:`.drive_options`, :mod:`.drive_sidecar`, :mod:`.drive_choice`,
  :mod:`.generic_drives` -- drive parameters, their sidecar files and the generic defaults;
* :mod:`.friction`, :mod:`.saturation` -- joint friction and motor torque limits of a drive;
* :mod:`.loading`, :mod:`.sources`, :mod:`.example_robots`, :mod:`.urdf_content`,
  :mod:`.mesh_paths` -- URDF files, example-robot-data, the IRIS arm, mesh paths;
* :mod:`.joints`, :mod:`.validation`, :mod:`.inertia` -- joint kinds, physical checks, repairs;
* :mod:`.assumptions` -- what a load assumed, said once (docs/your_own_arm.md).
"""

from flexjoint.model.drives import Drives, JointDrive
from flexjoint.model.errors import AmbiguousNameError, TorqueLimitError, UnknownNameError
from flexjoint.model.friction import Friction
from flexjoint.model.loading import load_example_robot, load_iris, load_robot, load_urdf
from flexjoint.model.robot import FlexibleJointRobot

__all__ = [
    "AmbiguousNameError",
    "Drives",
    "FlexibleJointRobot",
    "Friction",
    "JointDrive",
    "TorqueLimitError",
    "UnknownNameError",
    "load_example_robot",
    "load_iris",
    "load_robot",
    "load_urdf",
]
