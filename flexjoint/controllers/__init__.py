"""Controllers of the paper: motion stages, torque stages, their composition and baselines.

* Stage interfaces: :class:`MotionStage` ((17)/(25): ``tau_sd``, the ``q''``
  estimate (15), the parameter rate (31)) and :class:`TorqueStage` ((20)/(28): ``u``).
* Built-in stages: :class:`ConstrainedMotionStage` (17), :class:`AdaptiveMotionStage`
  (25)+(31), :class:`RigidMotionStage` (the rigid baseline), :class:`JointTorqueStage`
  (20), :class:`RobustTorqueStage` (28) with (30)/(40).
* Composed controllers: :class:`TwoStageController` and
  :class:`RigidBaselineController`, each owning one :class:`ControllerState`.
* Gains and references: :class:`MotionGains`, :class:`TorqueGains`,
  :func:`check_gains` (Lemma 1), :class:`GainCheck`, :class:`ConstrainedReference`,
  the joint trajectories :class:`Polynomial`, :class:`Spline` (:class:`Trajectory`).
* One call (:mod:`.recipe`): :func:`two_stage`, :func:`rigid_baseline`,
  :func:`own_model`, with :class:`Gains`, :class:`Adaptation`, :class:`Robust`.
"""

from flexjoint.controllers.base import ConstantTorque, Controller, ControlOutput
from flexjoint.controllers.errors import GainError, NoGainsError, TrajectoryError
from flexjoint.controllers.gains import (
    GainCheck,
    Gains,
    MotionGains,
    TorqueGains,
    check_gains,
)
from flexjoint.controllers.motion import (
    AdaptiveMotionStage,
    ConstrainedMotionStage,
    RigidMotionStage,
)
from flexjoint.controllers.options import Adaptation, Robust
from flexjoint.controllers.recipe import own_model, rigid_baseline, two_stage
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.rigid import RigidBaselineController
from flexjoint.controllers.stages import MotionStage, MotionTerms, NativeSpec, TorqueStage
from flexjoint.controllers.state import ControllerState
from flexjoint.controllers.torque import JointTorqueStage, RobustTorqueStage
from flexjoint.controllers.trajectories import Polynomial, Spline, Trajectory
from flexjoint.controllers.tuning.design import design_gains
from flexjoint.controllers.tuning.sampled import SampledMargin, sampled_margin
from flexjoint.controllers.two_stage import TwoStageController

__all__ = [
    "Adaptation",
    "AdaptiveMotionStage",
    "ConstantTorque",
    "ConstrainedMotionStage",
    "ConstrainedReference",
    "ControlOutput",
    "Controller",
    "ControllerState",
    "GainCheck",
    "GainError",
    "Gains",
    "JointTorqueStage",
    "MotionGains",
    "MotionStage",
    "MotionTerms",
    "NativeSpec",
    "NoGainsError",
    "Polynomial",
    "RigidBaselineController",
    "RigidMotionStage",
    "Robust",
    "RobustTorqueStage",
    "SampledMargin",
    "Spline",
    "TorqueGains",
    "TorqueStage",
    "Trajectory",
    "TrajectoryError",
    "TwoStageController",
    "check_gains",
    "design_gains",
    "own_model",
    "rigid_baseline",
    "sampled_margin",
    "two_stage",
]
