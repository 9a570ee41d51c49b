"""One call for the paper's controllers: :func:`two_stage` and :func:`rigid_baseline`.

Every controller that flexjoint builds (the named scenarios, the benchmark
cases, the native-step tests) comes from these two functions, so the stages,
their order and their options are written down once:

* :func:`two_stage` -- a motion stage ((17), or adaptive (25) with (31)) feeding a
  torque stage ((20), or robust (28) with law (40) or (30)): a
  :class:`~flexjoint.controllers.two_stage.TwoStageController`;
* :func:`rigid_baseline` -- the rigid-model motion stage applied directly
  (Section 4's baseline, Figs. 7-8): a
  :class:`~flexjoint.controllers.rigid.RigidBaselineController`.

The ``system`` given to either may be the plant's own
:class:`~flexjoint.system.constrained_robot.ConstrainedRobot`: the controller never uses it
directly. It builds **the controller's model**, its own copy of the system
(:func:`own_model`: the same constraints and partition on a separate
:class:`~flexjoint.model.robot.FlexibleJointRobot` object with its own ``pin.Model``),
optionally on a deliberately wrong robot (``model=robot.scaled(...)``, see
docs/scenario.md, parameter uncertainty), and rebinds the reference to that
copy. The plant is the truth; the controller only ever reads its model and the
measurements (docs/signals.md). The adaptive stage copies the model once more,
since its estimate rewrites the Pinocchio inertias.

Gains are :class:`~flexjoint.controllers.gains.Gains` (or a mapping of the five
gain names), or ``"auto"``: designed for the controller's model and period by
:func:`flexjoint.controllers.tuning.design.design_gains`. The options
:class:`~flexjoint.controllers.options.Adaptation` and
:class:`~flexjoint.controllers.options.Robust` are small frozen dataclasses,
validated when made.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from flexjoint.controllers.errors import GainError
from flexjoint.controllers.gains import GAIN_KEYS, Gains, MotionGains
from flexjoint.controllers.motion import (
    AdaptiveMotionStage,
    ConstrainedMotionStage,
    RigidMotionStage,
)
from flexjoint.controllers.options import Adaptation, Robust
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.rigid import FEEDBACKS, RigidBaselineController
from flexjoint.controllers.torque import JointTorqueStage, RobustTorqueStage
from flexjoint.controllers.two_stage import DERIVATIVES, TwoStageController
from flexjoint.estimation.binding import bind
from flexjoint.exceptions import ControllerError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.system.constrained_robot import ConstrainedRobot

#: A reference, or a function that builds one on the controller's system.
ReferenceLike = ConstrainedReference | Callable[[ConstrainedRobot], ConstrainedReference]


def _gains(gains: Gains | Mapping[str, Any], system: ConstrainedRobot) -> Gains:
    if not isinstance(gains, Gains):
        return Gains.from_mapping(gains, system.n, system.kappa)
    if (gains.n, gains.kappa) != (system.n, system.kappa):
        raise GainError(
            f"gains are for n = {gains.n} joints and kappa = {gains.kappa} constraint rows, but "
            f"the system has n = {system.n}, kappa = {system.kappa}: build them with "
            f"Gains.make({system.n}, {system.kappa}, ...)"
        )
    return gains


def _motion_gains(
    gains: Gains | MotionGains | Mapping[str, Any], system: ConstrainedRobot
) -> MotionGains:
    if isinstance(gains, Gains):
        return _gains(gains, system).motion
    if isinstance(gains, Mapping):
        unknown = sorted(set(gains) - set(GAIN_KEYS))
        if unknown:
            raise GainError(f"unknown gain name(s) {unknown}; use {list(GAIN_KEYS)}")
        missing = [k for k in ("K_lD", "Lambda_l") if k not in gains]
        if missing:
            raise GainError(f"gains {missing} missing (the rigid baseline needs K_lD, Lambda_l)")
        return MotionGains.make(
            system.n, system.kappa, gains["K_lD"], gains["Lambda_l"], gains.get("k_I", 0.0)
        )
    if not isinstance(gains, MotionGains):
        raise GainError(
            f"gains must be a Gains, a MotionGains or a mapping, got {type(gains).__name__}"
        )
    return gains  # its sizes are checked by the motion stage


def _reference(reference: ReferenceLike, system: ConstrainedRobot) -> ConstrainedReference:
    """``reference`` on ``system`` (the controller's model): built by it, or a rebound copy."""
    if isinstance(reference, ConstrainedReference):
        ref = reference
    elif callable(reference):
        ref = reference(system)
    else:
        raise ControllerError(
            f"reference must be a ConstrainedReference or a function of the system returning "
            f"one, got {type(reference).__name__}"
        )
    if not isinstance(ref, ConstrainedReference):
        raise ControllerError(
            f"reference must be a ConstrainedReference or a function of the system returning "
            f"one, got {type(ref).__name__}"
        )
    mine, its = system.independent.tolist(), ref.system.independent.tolist()
    if ref.system.n != system.n or ref.system.kappa != system.kappa or its != mine:
        raise ControllerError(
            f"the reference is for independent joints {its} of {ref.system.n}, the system has "
            f"{mine} of {system.n}: build the reference on a system with the same constraints "
            "and partition"
        )
    return rebind(ref, system)


def rebind(reference: ConstrainedReference, system: ConstrainedRobot) -> ConstrainedReference:
    """A copy of ``reference`` that follows ``system`` (the controller's model).

    The trajectory, the force profile and the start of ``sigma``'s warm start are
    kept; the arrays are copied, so the copy shares no mutable state with
    ``reference``. ``reference`` itself is returned if it is already on ``system``.

    Parameters
    ----------
    reference
        A reference (any :class:`~flexjoint.controllers.reference.ConstrainedReference`,
        task-space ones too) on a system with the same partition as ``system``.
    system
        The system the copy follows; only its kinematics are used (``sigma``).
    """
    if reference.system is system:
        return reference
    mine = copy.copy(reference)
    for name, value in vars(mine).items():
        if isinstance(value, np.ndarray):
            setattr(mine, name, value.copy())
    mine.system = system
    mine.reset()
    return mine


def _check_system(system: Any) -> None:
    if not isinstance(system, ConstrainedRobot):
        raise ControllerError(
            f"system must be a ConstrainedRobot (a robot on its constraints), got "
            f"{type(system).__name__}"
        )


def _controller_model(system: Any, model: Any) -> ConstrainedRobot:
    """The controller's own copy of ``system``, on a copy of ``model`` if one is given."""
    _check_system(system)
    if model is None:
        return own_model(system)
    if not isinstance(model, FlexibleJointRobot):
        raise ControllerError(
            f"model must be the controller's robot (a FlexibleJointRobot, e.g. "
            f"robot.scaled(1.2)) or None for an exact copy, got {type(model).__name__}"
        )
    if model.n != system.n or list(model.joint_names) != list(system.robot.joint_names):
        raise ControllerError(
            f"model has joints {list(model.joint_names)}, the system's robot has "
            f"{list(system.robot.joint_names)}: give the controller a model of the same arm"
        )
    if model is system.robot:
        return own_model(system)
    return own_model(system, model.with_drives(model.drives))  # its own pin.Model too


def _designed(gains: Any, ref: ConstrainedReference, period: float, derivatives: str) -> Any:
    """``gains``, or for ``"auto"`` those designed for ``ref`` (its system and motion)."""
    if not isinstance(gains, str):
        return gains
    if gains != "auto":
        raise GainError(
            f"gains must be Gains, a mapping of {list(GAIN_KEYS)} or 'auto', got {gains!r}"
        )
    try:
        from flexjoint.controllers.tuning.design import design_gains
    except ModuleNotFoundError as exc:
        if exc.name != "flexjoint.controllers.tuning.design":
            raise
        raise GainError(
            f"gains='auto' needs the gain design module {exc.name}, which this "
            "version lacks; pass gains=Gains.make(n, kappa, K_lD=..., Lambda_l=..., k_I=..., "
            "K_tD=..., Lambda_t=...) or a mapping of those names"
        ) from None
    return design_gains(ref.system, period, reference=ref, derivatives=derivatives)


def own_model(
    system: ConstrainedRobot, robot: FlexibleJointRobot | None = None
) -> ConstrainedRobot:
    """A controller's own model of ``system``: its constraints and partition on another robot.

    Parameters
    ----------
    system
        The system to model (e.g. the plant's).
    robot
        The model's robot, a separate object from ``system.robot`` (e.g.
        ``load_iris().scaled(...)`` for a deliberately wrong model); default an
        exact copy of ``system.robot`` (its own ``pin.Model``, the same drives).

    Raises
    ------
    ControllerError
        ``robot`` is ``system.robot`` itself.
    """
    _check_system(system)
    if robot is None:
        robot = system.robot.with_drives(system.robot.drives)  # copies the pin.Model
    elif robot is system.robot:
        raise ControllerError(
            "the controller's model must not share the system's robot object; pass a separate "
            "one (e.g. a fresh load or robot.scaled(...)), or leave robot=None for a copy"
        )
    return ConstrainedRobot(
        robot,
        system.constraints,
        independent=system.independent.tolist(),
        singular_tol=system.singular_tol,
        backend=system.backend,
    )


def two_stage(
    system: ConstrainedRobot,
    reference: ReferenceLike,
    gains: Gains | Mapping[str, Any] | str = "auto",
    adaptive: Adaptation | None = None,
    robust: Robust | None = None,
    *,
    model: FlexibleJointRobot | None = None,
    rigid_model: bool = False,
    derivatives: str = "difference",
    period: float = 1e-3,
    jet_step: float = 2e-4,
    backend: str = "auto",
    allow_unstable_gains: bool = False,
    estimator: Any = None,
) -> TwoStageController:
    """The two-stage controller (Fig. 1) in one call: a motion stage feeding a torque stage.

    Parameters
    ----------
    system
        The constrained robot to control, e.g. the plant's own system: the
        controller works on its own copy (:func:`own_model`), never on this object.
    reference
        ``q_d^1(t)``, ``lambda_d(t)``: a reference on ``system`` (or on any system
        with the same partition; it is rebound to the controller's model, see
        :func:`rebind`), or a function ``reference(model_system)`` that builds it
        on the controller's model.
    gains
        :class:`~flexjoint.controllers.gains.Gains`, a mapping with the keys
        ``K_lD, Lambda_l, k_I, K_tD, Lambda_t`` (scalars broadcast), or
        ``"auto"``: :func:`flexjoint.controllers.tuning.design.design_gains` for the
        controller's model, the reference's motion, ``period`` and ``derivatives``.
    adaptive
        :class:`~flexjoint.controllers.options.Adaptation`: the adaptive motion
        stage (25) with (31); None: parameters known, (17).
    robust
        :class:`~flexjoint.controllers.options.Robust`: the robust torque stage
        (28); None: (20).
    model
        The controller's robot, e.g. ``robot.scaled(1.2)`` for a deliberately
        wrong model (docs/scenario.md, parameter uncertainty); it is copied.
        None: an exact copy of ``system.robot``. The torque stage reads its drives.
    rigid_model
        The motion stage uses the rigid model ``D + I_m``, ``C + B_m`` (the
        baseline's law) instead of (17); not with ``adaptive``.
    derivatives, period, jet_step, backend, allow_unstable_gains
        As for :class:`~flexjoint.controllers.two_stage.TwoStageController`:
        ``tau_sd'``, ``tau_sd''`` by ``"difference"`` or ``"model"``; the control
        period [s]; the model-differencing step [s]; ``"auto"``, ``"native"`` or
        ``"python"``; build despite a failed Lemma 1 check.
    estimator
        The estimation stage between the sensors and the stages (docs/estimation.md):
        a :class:`~flexjoint.estimation.settings.KalmanFilter` or
        :class:`~flexjoint.estimation.settings.SavitzkyGolay` (bound here to the
        controller's model), or ``"none"``/None (default): the stages read the
        sensors directly, as without this option.

    Returns
    -------
    TwoStageController
        Its stages hold the controller's model (``controller.motion.system``),
        which shares no object with ``system`` beyond its immutable constraints.

    Raises
    ------
    ControllerError
        A bad option (named with its value); :class:`GainError` for gains that
        do not fit the system or fail Lemma 1, or ``"auto"`` without the design module.
    """
    mine = _controller_model(system, model)
    if adaptive is not None and not isinstance(adaptive, Adaptation):
        raise ControllerError(f"adaptive must be an Adaptation or None, got {adaptive!r}")
    if robust is not None and not isinstance(robust, Robust):
        raise ControllerError(f"robust must be a Robust or None, got {robust!r}")
    if rigid_model and adaptive is not None:
        raise ControllerError(
            "rigid_model=True has no adaptive variant; pass adaptive=None or rigid_model=False"
        )
    if derivatives not in DERIVATIVES:
        raise ControllerError(f"unknown derivatives={derivatives!r}; use one of {DERIVATIVES}")
    # before the gain design: bad settings fail fast; backend="python" is Python throughout
    est = bind(estimator, mine, period, backend="python" if backend == "python" else "auto")
    ref = _reference(reference, mine)
    g = _gains(_designed(gains, ref, period, derivatives), mine)
    motion: ConstrainedMotionStage
    if adaptive is not None:
        motion = AdaptiveMotionStage(
            mine, ref, g.motion, adaptive.gain, base=adaptive.base, q_ref=adaptive.q_ref
        )
    elif rigid_model:
        motion = RigidMotionStage(mine, ref, g.motion)
    else:
        motion = ConstrainedMotionStage(mine, ref, g.motion)
    torque: JointTorqueStage
    if robust is not None:
        torque = RobustTorqueStage(
            mine.robot, g.torque, law=robust.law, rho=robust.rho, epsilon=robust.epsilon
        )
    else:
        torque = JointTorqueStage(mine.robot, g.torque)
    return TwoStageController(
        motion,
        torque,
        period=period,
        derivatives=derivatives,
        jet_step=jet_step,
        allow_unstable_gains=allow_unstable_gains,
        backend=backend,
        estimator=est,
    )


def rigid_baseline(
    system: ConstrainedRobot,
    reference: ReferenceLike,
    gains: Gains | MotionGains | Mapping[str, Any] | str = "auto",
    *,
    model: FlexibleJointRobot | None = None,
    feedback: str = "link",
    period: float = 1e-3,
    backend: str = "auto",
) -> RigidBaselineController:
    """The rigid-model baseline of Section 4 in one call: ``u = tau_sd`` of (17) on the rigid model.

    The rigid model is ``D + I_m``, ``C + B_m`` of the controller's model.

    Parameters
    ----------
    system
        The constrained robot to control, e.g. the plant's own system: the
        controller works on its own copy (:func:`own_model`), never on this object.
    reference
        A reference on a system with the same partition (rebound to the
        controller's model), or ``reference(model_system)`` building it.
    gains
        :class:`~flexjoint.controllers.gains.Gains` (only its motion gains are
        used), :class:`~flexjoint.controllers.gains.MotionGains`, a mapping with
        ``K_lD, Lambda_l`` and optionally ``k_I`` (torque gains ignored), or
        ``"auto"`` (the motion gains of ``design_gains``).
    model
        The controller's robot (copied), e.g. ``robot.scaled(1.2)``; None: an
        exact copy of ``system.robot``.
    feedback
        ``"link"`` (Fig. 7) or ``"rotor"`` (Fig. 8): the angles fed to the rigid law as "q".
    period, backend
        Control period [s]; ``"auto"``, ``"native"`` or ``"python"``.

    Raises
    ------
    ControllerError
        A bad option (named with its value); :class:`GainError` for gains that do not fit.
    """
    mine = _controller_model(system, model)
    if feedback not in FEEDBACKS:
        raise ControllerError(f"unknown feedback {feedback!r}; use one of {FEEDBACKS}")
    ref = _reference(reference, mine)
    mg = _motion_gains(_designed(gains, ref, period, "difference"), mine)
    motion = RigidMotionStage(mine, ref, mg)
    return RigidBaselineController(motion, feedback, period, backend=backend)


__all__ = [
    "Adaptation",
    "Gains",
    "ReferenceLike",
    "Robust",
    "own_model",
    "rebind",
    "rigid_baseline",
    "two_stage",
]
