"""The two stage interfaces of the two-stage controller (Fig. 1), and their native hook.

A :class:`MotionStage` turns the measured link state and the controller state into
the desired joint torque ``tau_sd`` (eq. (17) or (25)), estimates ``q_l''`` from
(15) (Remark 2), gives the rate of its parameter estimate ((31)) and advances the
state over one period. A :class:`TorqueStage` turns ``tau_sd, tau_sd', tau_sd''``
and the measurement into the input torque ``u`` (eq. (20) or (28)).

The stages hold no state that changes from tick to tick: the composed controller
owns a :class:`~flexjoint.controllers.state.ControllerState` and passes it in.
Subclass either interface to write a stage of your own; it runs on the Python
backend. A stage runs on the compiled backend when :meth:`MotionStage.native_spec`
(or :meth:`TorqueStage.native_spec`) names a kernel of ``flexjoint._native_kernels``
(docs/native_stages.md says how to add one).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from flexjoint.controllers.gains import MotionGains, TorqueGains
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.state import ControllerState
from flexjoint.exceptions import ControllerError

if TYPE_CHECKING:
    from flexjoint.model.robot import FlexibleJointRobot
    from flexjoint.plant.measurement import Measurement
    from flexjoint.system.constrained_robot import ConstrainedRobot


@dataclass(frozen=True)
class NativeSpec:
    """How a stage runs in ``flexjoint._native_kernels``.

    Attributes
    ----------
    kind
        Name of a member of the module's ``MotionKind`` (motion stages) or
        ``TorqueLaw`` (torque stages) enum, e.g. ``"KNOWN"`` or ``"SINGLE"``.
    arrays
        The named arrays that kernel reads (gains, model arrays, bounds), e.g.
        ``{"K_lD": (n,), "Lambda_l": (n - kappa,), "k_I": (kappa,)}``.

    Raises
    ------
    ControllerError
        ``kind`` is not a non-empty upper-case name.
    """

    kind: str
    arrays: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (isinstance(self.kind, str) and self.kind and self.kind == self.kind.upper()):
            raise ControllerError(
                f"NativeSpec.kind must name an enum member of flexjoint._native_kernels "
                f"(upper case, e.g. 'KNOWN'), got {self.kind!r}"
            )
        object.__setattr__(self, "arrays", MappingProxyType(dict(self.arrays)))


@dataclass(frozen=True, slots=True)
class MotionTerms:
    """Intermediate quantities of one evaluation of a motion stage.

    Attributes
    ----------
    tau_sd
        Desired joint torque (n,) [N m].
    L, Ld
        ``L``, ``L'`` (n, n - kappa) of (11).
    J
        ``J_c`` (kappa, n).
    r
        ``r_l = q^1' - v^1`` (n - kappa,) [rad/s].
    lam_d
        Desired multipliers (kappa,).
    Y
        The regressor used (adaptive only), else None.
    D, b
        The model's ``D(q)`` (n, n) and ``C(q, q') q' + G(q)`` (n,) when the
        stage computed them (reused by :meth:`MotionStage.link_acceleration`), else None.
    """

    tau_sd: np.ndarray
    L: np.ndarray
    Ld: np.ndarray
    J: np.ndarray
    r: np.ndarray
    lam_d: np.ndarray
    Y: np.ndarray | None = None
    D: np.ndarray | None = None
    b: np.ndarray | None = None


class MotionStage(ABC):
    """The motion stage: ``(t, q, q', z, P_hat) -> tau_sd``, eq. (17)/(25).

    Parameters
    ----------
    system
        The controller's model of the constrained robot (a
        :class:`~flexjoint.system.constrained_robot.ConstrainedRobot`, never the plant's object).
    reference
        ``q_d^1(t)`` and ``lambda_d(t)`` on that system.
    gains
        :class:`~flexjoint.controllers.gains.MotionGains` (K_lD, Lambda_l, k_I); the
        composed controller checks them with the torque gains against Lemma 1.

    Raises
    ------
    ControllerError
        Gains or reference built for another arm.
    """

    def __init__(
        self, system: ConstrainedRobot, reference: ConstrainedReference, gains: MotionGains
    ) -> None:
        n, k = system.n, system.kappa
        if gains.K_lD.shape != (n,) or gains.Lambda_l.shape != (n - k,) or gains.k_I.shape != (k,):
            raise ControllerError(
                f"gains are for another arm: K_lD {gains.K_lD.shape}, Lambda_l "
                f"{gains.Lambda_l.shape}, k_I {gains.k_I.shape}; this one needs ({n},), "
                f"({n - k},), ({k},): build them with MotionGains.make({n}, {k}, ...)"
            )
        if reference.system.n != n or reference.system.kappa != k:
            raise ControllerError(
                f"reference was built for another constrained robot (n = {reference.system.n}, "
                f"kappa = {reference.system.kappa}); this one has n = {n}, kappa = {k}"
            )
        self.system = system
        self.robot: FlexibleJointRobot = system.robot
        self.reference = reference
        self.gains = gains

    def reset(self) -> None:
        """Restart the reference (the stage keeps no other run state)."""
        self.reference.reset()

    def initial_parameters(self) -> np.ndarray | None:
        """``P_hat`` at the start of a run (adaptive stages), else None."""
        return None

    @abstractmethod
    def desired_torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        z: np.ndarray,
        P_hat: np.ndarray | None = None,
    ) -> MotionTerms:
        """``tau_sd`` and its terms at time t [s], link state ``(q, q')`` (n,) [rad, rad/s].

        ``z`` (kappa,) is the force integral and ``P_hat`` the parameter estimate
        (None for stages that do not adapt), both from the controller state.
        """

    @abstractmethod
    def link_acceleration(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        tau_s: np.ndarray,
        P_hat: np.ndarray | None = None,
        terms: MotionTerms | None = None,
    ) -> np.ndarray:
        """The model's estimate of ``q_l''`` (n,) [rad/s^2] from (15) (Remark 2).

        ``tau_s`` (n,) [N m] is the measured spring torque; ``terms`` from
        :meth:`desired_torque` at the same ``(q, q', P_hat)`` may be reused.
        """

    def parameter_rate(self, t: float, terms: MotionTerms) -> np.ndarray | None:
        """``P_hat'`` for these terms (the update law (31) of adaptive stages), else None."""
        return None

    def advance(
        self,
        state: ControllerState,
        period: float,
        lam: np.ndarray,
        terms: MotionTerms,
        rate: np.ndarray | None = None,
    ) -> ControllerState:
        """The state one period [s] on, rectangle rule: ``z + T (lambda - lambda_d)``, eq. (17).

        With an estimate, ``P_hat + T P_hat'`` too (``rate`` = :meth:`parameter_rate`
        for these terms, computed here when None). The differencing entries are kept.
        """
        z = state.z + period * (lam - terms.lam_d)
        P_hat = state.P_hat
        if P_hat is not None:
            if rate is None:
                rate = self.parameter_rate(0.0, terms)
            if rate is not None:
                P_hat = P_hat + period * rate
        return state.replace(z=z, P_hat=P_hat)

    def native_spec(self) -> NativeSpec | None:
        """The compiled kernel that reproduces this stage exactly, or None (Python only).

        A subclass inherits None unless it overrides this: it may change any method.
        """
        return None


class TorqueStage(ABC):
    """The torque stage: ``(measurement, tau_sd, tau_sd', tau_sd'', q'') -> u``, eq. (20)/(28).

    Parameters
    ----------
    robot
        The controller's model of the robot (a
        :class:`~flexjoint.model.robot.FlexibleJointRobot`; its drives give the parameters).
        The stage acts on its n_f flexible joints only (docs/rigid_joints.md).
    gains
        :class:`~flexjoint.controllers.gains.TorqueGains` (K_tD, Lambda_t), (n_f,), or
        (n,) with one entry per joint, of which the flexible joints' are kept.

    Raises
    ------
    ControllerError
        Gains for another number of joints.
    """

    def __init__(self, robot: FlexibleJointRobot, gains: TorqueGains) -> None:
        n, nf = robot.n, robot.n_flexible
        shapes = {gains.K_tD.shape, gains.Lambda_t.shape}
        if nf != n and shapes == {(n,)}:  # one gain per joint: the flexible joints' are used
            f = robot.flexible_index
            gains = TorqueGains(gains.K_tD[f], gains.Lambda_t[f])
        elif shapes != {(nf,)}:
            raise ControllerError(
                f"torque gains K_tD {gains.K_tD.shape}, Lambda_t {gains.Lambda_t.shape} do not fit "
                f"the {nf} flexible joints: build them with TorqueGains.make({nf}, ...)"
            )
        self.robot = robot
        #: (n_f,) gains of the flexible joints (docs/rigid_joints.md: a rigid joint has none).
        self.gains = gains

    def joint_gains(self) -> TorqueGains:
        """The gains (n,) per joint, 1 (unused) on a rigid joint (for the gain checks)."""
        r, g = self.robot, self.gains
        if r.n_flexible == r.n:
            return g
        K, lam = np.ones(r.n), np.ones(r.n)
        K[r.flexible_index], lam[r.flexible_index] = g.K_tD, g.Lambda_t
        return TorqueGains(K, lam)

    def reset(self) -> None:  # noqa: B027 - optional hook
        """Clear run state (the built-in stages have none)."""

    @abstractmethod
    def control(
        self,
        m: Measurement,
        tau_sd: np.ndarray,
        d1: np.ndarray,
        d2: np.ndarray,
        ddq: np.ndarray,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Input torque ``u`` (n_f,) [N m] of the flexible joints and values to log.

        ``tau_sd``, ``d1``, ``d2`` are ``tau_sd`` [N m], ``tau_sd'`` [N m/s] and
        ``tau_sd''`` [N m/s^2] of the flexible joints (n_f,); ``ddq`` is the motion
        stage's ``q_l''`` estimate (n,) [rad/s^2] of all joints.
        """

    def native_spec(self) -> NativeSpec | None:
        """The compiled torque law that reproduces this stage exactly, or None (Python only)."""
        return None


__all__ = ["MotionStage", "MotionTerms", "NativeSpec", "TorqueStage"]
