"""flexjoint: flexible-joint robot arms in constrained motion, on Pinocchio.

Load a URDF arm, give its joints drives (rotor inertia, rotor damping, joint
spring), put its end effector on a rigid surface, and run the two-stage
motion/force controllers of Lin & Goldenberg in a closed loop.

The top level holds what a user needs for that: robots and systems, the plant,
constraints, trajectories, the controllers (their stages, gains, references and
the recipe functions that compose them), the simulator, run logs and the errors.
Plumbing lives in its submodule (:mod:`flexjoint.plant.integrators`,
:mod:`flexjoint.model.drives`, :mod:`flexjoint.model.robot`,
:mod:`flexjoint.system.constrained_robot`).
"""

from __future__ import annotations

from flexjoint._version import __version__
from flexjoint.analysis.summary import RunSummary, summarize
from flexjoint.analysis.taskspace_metrics import relative_force_error, tool_path_error
from flexjoint.controllers import (
    AdaptiveMotionStage,
    ConstantTorque,
    ConstrainedMotionStage,
    ConstrainedReference,
    Controller,
    ControllerState,
    ControlOutput,
    GainCheck,
    JointTorqueStage,
    MotionGains,
    MotionStage,
    MotionTerms,
    RigidBaselineController,
    RigidMotionStage,
    RobustTorqueStage,
    SampledMargin,
    TorqueGains,
    TorqueStage,
    TwoStageController,
    check_gains,
    design_gains,
    sampled_margin,
)
from flexjoint.controllers.gains import Gains
from flexjoint.controllers.recipe import Adaptation, Robust, own_model, rigid_baseline, two_stage
from flexjoint.controllers.trajectories import Polynomial, Spline, Trajectory
from flexjoint.exceptions import (
    AmbiguousNameError,
    AssumptionWarning,
    ConstraintError,
    ControllerError,
    DivergenceError,
    DriveError,
    EstimatorError,
    FileWriteError,
    FlexJointError,
    GainError,
    NativeUnavailableError,
    NoGainsError,
    OffConstraintError,
    RobotModelError,
    RosError,
    RosUnavailableError,
    RunLogError,
    ScenarioError,
    SchedulerError,
    SensorError,
    SimulationError,
    SimulationInterrupted,
    SingularConstraintError,
    SweepError,
    SweepSpecError,
    SweepStoreError,
    TorqueLimitError,
    TrajectoryError,
    UnknownNameError,
    UnreachableConstraintError,
    ViewerError,
)
from flexjoint.loop.runlog import RunLog
from flexjoint.loop.simulation import simulate
from flexjoint.model.drives import Drives, JointDrive
from flexjoint.model.friction import Friction
from flexjoint.model.loading import load_example_robot, load_iris, load_robot, load_urdf
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.plant.measurement import Measurement, RotorMeasurement
from flexjoint.plant.plant import Plant
from flexjoint.scenarios.table import table_under
from flexjoint.system import Constraint, Line, Plane, Sphere, UserConstraint
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.taskspace import (
    CirclePath,
    ForceProfile,
    LinePath,
    TaskSpaceReference,
    WaypointPath,
    task_space_reference,
)

__all__ = [
    "Adaptation",
    "AssumptionWarning",
    "AdaptiveMotionStage",
    "AmbiguousNameError",
    "CirclePath",
    "ConstantTorque",
    "ConstrainedMotionStage",
    "ConstrainedReference",
    "ConstrainedRobot",
    "Constraint",
    "ConstraintError",
    "ControlOutput",
    "Controller",
    "ControllerError",
    "ControllerState",
    "DivergenceError",
    "DriveError",
    "EstimatorError",
    "Drives",
    "FileWriteError",
    "FlexJointError",
    "FlexibleJointRobot",
    "Friction",
    "ForceProfile",
    "GainCheck",
    "GainError",
    "NoGainsError",
    "Gains",
    "JointDrive",
    "JointTorqueStage",
    "Line",
    "LinePath",
    "Measurement",
    "MotionGains",
    "MotionStage",
    "MotionTerms",
    "NativeUnavailableError",
    "OffConstraintError",
    "Plane",
    "Plant",
    "Polynomial",
    "RigidBaselineController",
    "RigidMotionStage",
    "RobotModelError",
    "Robust",
    "RobustTorqueStage",
    "RosError",
    "RosUnavailableError",
    "RotorMeasurement",
    "RunLog",
    "RunSummary",
    "RunLogError",
    "SampledMargin",
    "ScenarioError",
    "SchedulerError",
    "SensorError",
    "SimulationError",
    "SimulationInterrupted",
    "SingularConstraintError",
    "TorqueLimitError",
    "Sphere",
    "Spline",
    "SweepError",
    "SweepSpecError",
    "SweepStoreError",
    "TaskSpaceReference",
    "TorqueGains",
    "TorqueStage",
    "Trajectory",
    "TrajectoryError",
    "TwoStageController",
    "UnknownNameError",
    "UnreachableConstraintError",
    "UserConstraint",
    "ViewerError",
    "WaypointPath",
    "__version__",
    "check_gains",
    "design_gains",
    "load_example_robot",
    "load_iris",
    "load_robot",
    "load_urdf",
    "own_model",
    "rigid_baseline",
    "sampled_margin",
    "simulate",
    "summarize",
    "table_under",
    "task_space_reference",
    "relative_force_error",
    "tool_path_error",
    "two_stage",
]
