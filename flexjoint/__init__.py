"""flexjoint: flexible-joint robot arms in constrained motion, on Pinocchio.

Load a URDF arm, give its joints drives (rotor inertia, rotor damping, joint
spring), put its end effector on a rigid surface, and run the two-stage
motion/force controllers of Lin & Goldenberg in a closed loop.
"""

from ._version import __version__
from .constraints import Constraint, Line, Plane, Sphere, UserConstraint
from .controllers.base import ConstantTorque, Controller, ControlOutput
from .drives import Drives, JointDrive, reflect
from .exceptions import (
    ConstraintError,
    ControllerError,
    DivergenceError,
    DriveError,
    FlexJointError,
    GainError,
    NativeUnavailableError,
    OffConstraintError,
    RobotModelError,
    RunLogError,
    ScenarioError,
    SimulationError,
    SingularConstraintError,
    TrajectoryError,
    UnknownNameError,
    UnreachableConstraintError,
    ViewerError,
)
from .integrators import integrate_interval, rk4_step
from .loading import load_example_robot, load_iris, load_robot, load_urdf
from .measurement import Measurement, RotorMeasurement
from .plant import Plant
from .reduced import ConstrainedRobot, ConstraintKinematics
from .robot import FlexibleJointRobot, RobotSource, default_drive
from .runlog import RunLog
from .simulation import simulate

__all__ = [
    "ConstantTorque",
    "ConstrainedRobot",
    "Constraint",
    "ConstraintError",
    "ConstraintKinematics",
    "ControlOutput",
    "Controller",
    "ControllerError",
    "DivergenceError",
    "DriveError",
    "Drives",
    "FlexJointError",
    "FlexibleJointRobot",
    "GainError",
    "JointDrive",
    "Line",
    "Measurement",
    "NativeUnavailableError",
    "OffConstraintError",
    "Plane",
    "Plant",
    "RobotModelError",
    "RobotSource",
    "RotorMeasurement",
    "RunLog",
    "RunLogError",
    "ScenarioError",
    "SimulationError",
    "SingularConstraintError",
    "Sphere",
    "TrajectoryError",
    "UnknownNameError",
    "UnreachableConstraintError",
    "UserConstraint",
    "ViewerError",
    "__version__",
    "default_drive",
    "integrate_interval",
    "load_example_robot",
    "load_iris",
    "load_robot",
    "load_urdf",
    "reflect",
    "rk4_step",
    "simulate",
]
