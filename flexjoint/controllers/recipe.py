"""One recipe for the paper's controllers: :func:`two_stage` and :func:`rigid_baseline`.

Every controller that flexjoint builds (the named scenarios, the benchmark
cases, the native-step tests) comes from these two functions, so the stages,
their order and their options are written down once:

* :func:`two_stage` -- a motion stage ((17), or adaptive (25) with (31)) feeding a
  torque stage ((20), or robust (28) with law (40) or (30)): a
  :class:`~flexjoint.controllers.two_stage.TwoStageController`;
* :func:`rigid_baseline` -- the rigid-model motion stage applied directly
  (Section 4's baseline, Figs. 7-8): a
  :class:`~flexjoint.controllers.rigid.RigidBaselineController`.

The ``system`` given to either is **the controller's model**: its own
:class:`~flexjoint.reduced.ConstrainedRobot`, built on its own
:class:`~flexjoint.robot.FlexibleJointRobot` object, separate from the plant's
(the plant is the truth; the controller only ever reads its model, see
docs/signals.md). It may be deliberately wrong (``robot.scaled(...)``, see
docs/scenario.md, parameter uncertainty). The adaptive stage copies it once
more, since its estimate rewrites the Pinocchio inertias.

:func:`own_model` builds such a copy of a system (same constraints, same
partition, a separate robot object). The options are small frozen dataclasses,
validated when made:
:class:`~flexjoint.controllers.gains.Gains` (or a mapping of the five gain
names), :class:`Adaptation` and :class:`Robust`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import ControllerError, GainError
from ..reduced import ConstrainedRobot
from ..robot import FlexibleJointRobot
from .gains import GAIN_KEYS, Gains, MotionGains, diagonal, frozen_vector
from .motion import AdaptiveMotionStage, ConstrainedMotionStage, RigidMotionStage
from .reference import ConstrainedReference
from .rigid import FEEDBACKS, RigidBaselineController
from .torque import LAWS, JointTorqueStage, RobustTorqueStage
from .two_stage import DERIVATIVES, TwoStageController

#: A reference, or a function that builds one on the controller's system.
ReferenceLike = ConstrainedReference | Callable[[ConstrainedRobot], ConstrainedReference]


def _numbers(value: Any, name: str, error: type[ControllerError]) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be numbers, got {value!r}") from None


def _bound(value: Any, name: str, *, positive: bool) -> Any:
    """``value`` as a float or a read-only 1-D copy, entries finite and >= 0 (> 0)."""
    arr = _numbers(value, name, GainError)
    if arr.ndim == 0:
        return float(diagonal(arr, 1, name, allow_zero=not positive)[0])
    if arr.ndim > 1 or arr.size == 0:
        raise GainError(
            f"{name} must be a scalar or a non-empty 1-D array, got shape {arr.shape} ({value!r})"
        )
    return frozen_vector(arr, name, allow_zero=not positive)


@dataclass(frozen=True)
class Adaptation:
    """Option of :func:`two_stage`: adapt the link parameters, eq. (25) with (31).

    Attributes
    ----------
    gain
        ``Gamma^-1``: a scalar or the (r,) diagonal, finite and >= 0
        [parameter units^2 / (N m rad)]; r = 10 n, or the number of base
        parameters with ``base``.
    base
        Adapt the identifiable base parameters only
        (:func:`~flexjoint.regressors.base_parameters`).
    q_ref
        A configuration (n,) [rad] on the constraint around which the base
        parameters are found; needed with ``base``.
    """

    gain: Any = 1.0
    base: bool = False
    q_ref: Any = None

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "gain", _bound(self.gain, "Adaptation gain (Gamma^-1)", positive=False)
        )
        if not isinstance(self.base, bool):
            raise ControllerError(f"Adaptation base must be True or False, got {self.base!r}")
        if self.q_ref is not None:
            q = _numbers(self.q_ref, "Adaptation q_ref", ControllerError)
            if q.ndim != 1 or not np.all(np.isfinite(q)):
                raise ControllerError(
                    f"Adaptation q_ref must be a finite 1-D configuration [rad], got {self.q_ref!r}"
                )
            q = q.copy()
            q.setflags(write=False)
            object.__setattr__(self, "q_ref", q)
        if self.base and self.q_ref is None:
            raise ControllerError(
                "Adaptation(base=True) needs q_ref, a configuration on the constraint "
                "around which the base parameters are found"
            )


@dataclass(frozen=True)
class Robust:
    """Option of :func:`two_stage`: the robust torque stage (28).

    Attributes
    ----------
    law
        ``"per-parameter"`` (40): a bound and a layer per component of ``P_t``;
        ``"single"`` (30): one bound and one layer.
    rho
        Bounds [units of ``P_t``]: None for the default ``0.5 |P_t_hat|`` per component
        (or ``0.5 ||P_t_hat||`` for ``"single"``, see docs/scenario.md), else a
        scalar or (4 n + 1,) vector, finite and >= 0.
    epsilon
        Boundary layer(s), finite and > 0, a scalar or (4 n + 1,).
    """

    law: str = "per-parameter"
    rho: Any = None
    epsilon: Any = 0.3

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise ControllerError(f"unknown robust law {self.law!r}; use one of {LAWS}")
        if self.rho is not None:
            object.__setattr__(self, "rho", _bound(self.rho, "Robust rho", positive=False))
        object.__setattr__(self, "epsilon", _bound(self.epsilon, "Robust epsilon", positive=True))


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
    ref = reference if isinstance(reference, ConstrainedReference) else reference(system)
    if not isinstance(ref, ConstrainedReference):
        raise ControllerError(
            f"reference must be a ConstrainedReference or a function of the system returning "
            f"one, got {type(ref).__name__}"
        )
    mine, its = system.independent.tolist(), ref.system.independent.tolist()
    if ref.system.n != system.n or its != mine:
        raise ControllerError(
            f"the reference is for independent joints {its} of {ref.system.n}, the system has "
            f"{mine} of {system.n}: build the reference on the controller's system"
        )
    return ref


def _check_system(system: Any) -> None:
    if not isinstance(system, ConstrainedRobot):
        raise ControllerError(
            f"system must be the controller's own ConstrainedRobot, got {type(system).__name__}"
        )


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
    gains: Gains | Mapping[str, Any],
    *,
    adaptive: Adaptation | None = None,
    robust: Robust | None = None,
    rigid_model: bool = False,
    derivatives: str = "difference",
    period: float = 1e-3,
    jet_step: float = 2e-4,
    backend: str = "auto",
    allow_unstable_gains: bool = False,
) -> TwoStageController:
    """The two-stage controller (Fig. 1): a motion stage feeding a torque stage.

    Parameters
    ----------
    system
        The controller's own model of the constrained robot (never the plant's
        object; see the module docstring). The torque stage reads the drives of
        ``system.robot``.
    reference
        ``q_d^1(t)``, ``lambda_d(t)`` on ``system``, or a function
        ``reference(system)`` that builds it.
    gains
        :class:`~flexjoint.controllers.gains.Gains`, or a mapping with the keys
        ``K_lD, Lambda_l, k_I, K_tD, Lambda_t`` (scalars broadcast).
    adaptive
        :class:`Adaptation`: the adaptive motion stage (25) with (31); None:
        parameters known, (17).
    robust
        :class:`Robust`: the robust torque stage (28); None: (20).
    rigid_model
        The motion stage uses the rigid model ``D + I_m``, ``C + B_m`` (the
        baseline's law) instead of (17); not with ``adaptive``.
    derivatives, period, jet_step, backend, allow_unstable_gains
        As for :class:`~flexjoint.controllers.two_stage.TwoStageController`:
        ``tau_sd'``, ``tau_sd''`` by ``"difference"`` or ``"model"``; the control
        period [s]; the model-differencing step [s]; ``"auto"``, ``"native"`` or
        ``"python"``; build despite a failed Lemma 1 check.

    Raises
    ------
    ControllerError
        A bad option (named with its value); :class:`GainError` for gains that
        do not fit the system or fail Lemma 1.
    """
    _check_system(system)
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
    g = _gains(gains, system)
    ref = _reference(reference, system)
    motion: ConstrainedMotionStage
    if adaptive is not None:
        motion = AdaptiveMotionStage(
            system, ref, g.motion, adaptive.gain, base=adaptive.base, q_ref=adaptive.q_ref
        )
    elif rigid_model:
        motion = RigidMotionStage(system, ref, g.motion)
    else:
        motion = ConstrainedMotionStage(system, ref, g.motion)
    torque: JointTorqueStage
    if robust is not None:
        torque = RobustTorqueStage(
            system.robot, g.torque, law=robust.law, rho=robust.rho, epsilon=robust.epsilon
        )
    else:
        torque = JointTorqueStage(system.robot, g.torque)
    return TwoStageController(
        motion,
        torque,
        period=period,
        derivatives=derivatives,
        jet_step=jet_step,
        allow_unstable_gains=allow_unstable_gains,
        backend=backend,
    )


def rigid_baseline(
    system: ConstrainedRobot,
    reference: ReferenceLike,
    gains: Gains | MotionGains | Mapping[str, Any],
    *,
    feedback: str = "link",
    period: float = 1e-3,
    backend: str = "auto",
) -> RigidBaselineController:
    """The rigid-model baseline of Section 4: ``u = tau_sd`` of (17) on ``D + I_m``, ``C + B_m``.

    Parameters
    ----------
    system
        The controller's own model of the constrained robot (never the plant's object).
    reference
        ``q_d^1(t)``, ``lambda_d(t)`` on ``system``, or ``reference(system)`` building it.
    gains
        :class:`~flexjoint.controllers.gains.Gains` (only its motion gains are
        used), :class:`~flexjoint.controllers.gains.MotionGains`, or a mapping
        with ``K_lD, Lambda_l`` and optionally ``k_I`` (torque gains ignored).
    feedback
        ``"link"`` (Fig. 7) or ``"rotor"`` (Fig. 8): the angles fed to the rigid law as "q".
    period, backend
        Control period [s]; ``"auto"``, ``"native"`` or ``"python"``.

    Raises
    ------
    ControllerError
        A bad option (named with its value); :class:`GainError` for gains that do not fit.
    """
    _check_system(system)
    if feedback not in FEEDBACKS:
        raise ControllerError(f"unknown feedback {feedback!r}; use one of {FEEDBACKS}")
    mg = _motion_gains(gains, system)
    motion = RigidMotionStage(system, _reference(reference, system), mg)
    return RigidBaselineController(motion, feedback, period, backend=backend)


__all__ = ["Adaptation", "ReferenceLike", "Robust", "own_model", "rigid_baseline", "two_stage"]
