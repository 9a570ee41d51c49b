"""flexjoint: flexible-joint robot arms in constrained motion, on Pinocchio.

Load a URDF arm, give its joints drives (rotor inertia, rotor damping, joint
spring), put its end effector on a rigid surface, and run the two-stage
motion/force controllers of Lin & Goldenberg in a closed loop.

The top level holds what README.md and the notebooks use, about 40 names: loading
robots and their drives, the constrained robot and its surfaces, the plant, the
sensors, references (joint trajectories and tool paths), the one-call controllers
and their gain design, :func:`simulate`, the run log, its summary, and the errors a
caller catches around them. Everything else lives in its subpackage, each with an
explicit ``__all__``: :mod:`flexjoint.model`, :mod:`flexjoint.system`,
:mod:`flexjoint.plant`, :mod:`flexjoint.sensors`, :mod:`flexjoint.estimation`,
:mod:`flexjoint.controllers` (stages, composed controllers, gains),
:mod:`flexjoint.taskspace`, :mod:`flexjoint.loop`, :mod:`flexjoint.analysis`,
:mod:`flexjoint.scenarios`, and the tools (:mod:`flexjoint.viewer`,
:mod:`flexjoint.sweeps`, :mod:`flexjoint.ros`).
"""

from __future__ import annotations

from flexjoint._version import __version__
from flexjoint.analysis.summary import summarize
from flexjoint.analysis.taskspace_metrics import relative_force_error, tool_path_error
from flexjoint.controllers.base import ConstantTorque
from flexjoint.controllers.options import Adaptation, Robust
from flexjoint.controllers.recipe import two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Polynomial, Spline
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.exceptions import (
    AssumptionWarning,
    ConstraintError,
    ControllerError,
    DivergenceError,
    DriveError,
    FlexJointError,
    RobotModelError,
    SimulationError,
    SimulationInterrupted,
)
from flexjoint.loop.runlog import RunLog
from flexjoint.loop.simulation import simulate
from flexjoint.model.drives import Drives, JointDrive
from flexjoint.model.loading import load_example_robot, load_iris, load_urdf
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.table import table_under
from flexjoint.sensors.settings import Sensors
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.system.shapes import Line, Plane, Sphere
from flexjoint.taskspace.force import ForceProfile
from flexjoint.taskspace.paths import CirclePath, LinePath
from flexjoint.taskspace.reference import task_space_reference

__all__ = [
    "__version__",
    # robots and drives
    "FlexibleJointRobot",
    "JointDrive",
    "Drives",
    "load_iris",
    "load_example_robot",
    "load_urdf",
    # the robot on its surface
    "ConstrainedRobot",
    "Sphere",
    "Plane",
    "Line",
    "table_under",
    # the plant, the sensors, the loop and its log
    "Plant",
    "Sensors",
    "simulate",
    "RunLog",
    # references
    "Polynomial",
    "Spline",
    "ConstrainedReference",
    "CirclePath",
    "LinePath",
    "ForceProfile",
    "task_space_reference",
    # controllers
    "two_stage",
    "Adaptation",
    "Robust",
    "design_gains",
    "ConstantTorque",
    # verdicts
    "summarize",
    "tool_path_error",
    "relative_force_error",
    # errors (the others live with the subpackage that raises them: flexjoint.SUB.errors)
    "FlexJointError",
    "RobotModelError",
    "DriveError",
    "ConstraintError",
    "ControllerError",
    "SimulationError",
    "DivergenceError",
    "SimulationInterrupted",
    "AssumptionWarning",
]
