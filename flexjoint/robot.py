"""Flexible-joint robots: a Pinocchio link model plus one drive per joint.

Link dynamics of eq. (1) -- ``D(q)``, ``C(q, q')`` (Christoffel form, so that
``D' - 2C`` is skew), ``G(q)`` -- come from Pinocchio; rotor-side terms of (2)
and the torque-level form (16) come from the drives.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .drives import Drives, JointDrive
from .exceptions import DriveError, RobotModelError, UnknownNameError
from .friction import LINK_WIDTH, link_friction_torque, setup_friction
from .joints import revolute_model
from .saturation import TorqueLimits, limited_drives
from .sources import RobotSource, build_visual_model
from .validation import joint_arrays


class FlexibleJointRobot:
    """A serial arm with a flexible drive on every joint.

    Parameters
    ----------
    model
        Pinocchio model with only 1-dof joints (revolute, continuous or
        prismatic); it is copied, never modified. Continuous (unbounded
        revolute) joints become revolute joints without a limit whose
        coordinate is the angle [rad] (:func:`flexjoint.joints.revolute_model`).
    drives
        One :class:`~flexjoint.drives.JointDrive` for every joint of ``model``.
    name
        Display name.
    source
        How the model was loaded (kept in run logs).
    urdf_friction
        Keep the link-side damping and friction of the URDF's ``<dynamics>``
        (``model.damping``, ``model.friction``; default) or set them to zero in this
        robot's copy of the model (plant and controller then both ignore them).
    link_friction_width
        Width w_l [rad/s] of the link-side Coulomb ``tanh(q'/w_l)``
        (:data:`flexjoint.friction.LINK_WIDTH`; docs/friction.md).
    """

    def __init__(
        self,
        model: pin.Model,
        drives: Drives,
        *,
        name: str | None = None,
        source: RobotSource | None = None,
        urdf_friction: bool = True,
        link_friction_width: float = LINK_WIDTH,
    ) -> None:
        self.model = revolute_model(model)  # a copy; continuous joints become angles
        self.data = self.model.createData()
        self.name = name or model.name
        self.source = source
        self.joint_names: tuple[str, ...] = tuple(self.model.names[1:])
        for jid in range(1, self.model.njoints):
            joint = self.model.joints[jid]
            if joint.nq != 1 or joint.nv != 1:
                raise RobotModelError(
                    f"joint {self.model.names[jid]!r} is a {joint.shortname()} with nq={joint.nq}, "
                    f"nv={joint.nv}; flexjoint needs 1-dof joints (revolute, continuous or "
                    "prismatic): lock it (locked_joints=[...]) or give it one of those types"
                )
        for jid in range(1, self.model.njoints):
            inertia = self.model.inertias[jid]
            if not inertia.mass > 0:
                raise RobotModelError(
                    f"the body moved by joint {self.model.names[jid]!r} has mass {inertia.mass!r}; "
                    "every moving link needs a positive mass: fix its <inertial> in the URDF"
                )
        unknown = [n for n in drives.names if n not in self.joint_names]
        if unknown:
            raise DriveError(
                f"drives given for joints {unknown} that the model does not have; "
                f"its joints are {list(self.joint_names)}"
            )
        missing = [n for n in self.joint_names if n not in drives]
        if missing:
            raise DriveError(
                f"no drive for joints {missing}; give each joint a drive (sidecar file or "
                "drives=...), or lock the joint"
            )
        self.drives = drives
        self.rotor_inertia, self.rotor_damping, self.stiffness = drives.arrays(self.joint_names)
        self.gravity_vector = np.array(self.model.gravity.linear)
        self.torque_limit = drives.torque_limits(self.joint_names)  # (n,) [N m], inf: none
        width, d, f_c, motor = setup_friction(self, urdf_friction, link_friction_width)
        self.link_friction_width: float = width  # w_l [rad/s]
        self.link_damping: np.ndarray = d  # (n,) [N m s/rad], URDF <dynamics damping>
        self.link_coulomb: np.ndarray = f_c  # (n,) [N m], URDF <dynamics friction>
        self.motor_friction_arrays: tuple[np.ndarray, ...] = motor  # (F_c, F_s, v_s, w)
        self.has_link_friction = bool(np.any(d) or np.any(f_c))
        self.has_motor_friction = bool(np.any(motor[0]) or np.any(motor[1]))
        self._stribeck_peak = motor[1] - motor[0]  # F_s - F_c, for the plant's hot path

    # ----------------------------------------------------------- basics
    @property
    def n(self) -> int:
        """Number of joints (= nq = nv)."""
        return int(self.model.nv)

    def __repr__(self) -> str:
        return (
            f"FlexibleJointRobot(name={self.name!r}, n={self.n}, joints={list(self.joint_names)})"
        )

    def frame_id(self, name: str | int) -> int:
        """Index of a frame by name or index (``"name@parent_joint"`` for a name used twice).

        See :func:`flexjoint.validation.resolve_frame` for the forms and errors.
        """
        from .validation import resolve_frame

        return resolve_frame(self.model, name)

    def joint_index(self, name: str) -> int:
        """Index in ``q`` of a joint by name."""
        if name not in self.joint_names:
            raise UnknownNameError(
                f"joint {name!r} does not exist; joints are {list(self.joint_names)}"
            )
        return self.joint_names.index(name)

    def check_q(self, q: np.ndarray, what: str = "q") -> np.ndarray:
        """Return ``q`` as a float (n,) array or raise a clear error."""
        arr = np.asarray(q, dtype=float)
        if arr.shape != (self.n,):
            raise RobotModelError(f"{what} must have shape ({self.n},), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise RobotModelError(f"{what} must be finite, got {arr}")
        return arr

    def neutral(self) -> np.ndarray:
        """Neutral configuration (n,) [rad or m]."""
        return np.array(pin.neutral(self.model))

    # -------------------------------------------------------- link dynamics (1)
    @joint_arrays(1)
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Link inertia matrix ``D(q)`` (n, n) [kg m^2], symmetric (Pinocchio CRBA)."""
        M = pin.crba(self.model, self.data, q)
        return np.array(M)

    @joint_arrays(2)
    def coriolis_matrix(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Christoffel-form Coriolis matrix ``C(q, q')`` (n, n) [N m s/rad]."""
        return np.array(pin.computeCoriolisMatrix(self.model, self.data, q, v))

    @joint_arrays(1)
    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torque ``G(q)`` (n,) [N m]."""
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))

    @joint_arrays(2)
    def nonlinear_effects(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``C(q, q') q' + G(q)`` (n,) [N m] (Pinocchio RNEA at zero acceleration)."""
        return np.array(pin.nonLinearEffects(self.model, self.data, q, v))

    @joint_arrays(1)
    def potential_energy(self, q: np.ndarray) -> float:
        """Gravitational potential energy of the links [J]."""
        return float(pin.computePotentialEnergy(self.model, self.data, q))

    @joint_arrays(2)
    def kinetic_energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """Kinetic energy of the links [J]."""
        return float(pin.computeKineticEnergy(self.model, self.data, q, v))

    # ----------------------------------------------------- drives (2), (3), (16)
    def spring_torque(self, q: np.ndarray, qm: np.ndarray) -> np.ndarray:
        """``tau_s = K_s (q_m - q_l)`` (n,) [N m], eq. (3)."""
        return self.stiffness * (qm - q)

    @property
    def torque_inertia(self) -> np.ndarray:
        """Diagonal of ``I_ts = I_m K_s^-1`` (n,) [kg m^2 rad/(N m)], eq. (16)."""
        return self.rotor_inertia / self.stiffness

    @property
    def torque_damping(self) -> np.ndarray:
        """Diagonal of ``B_ts = B_m K_s^-1`` (n,) [s], eq. (16)."""
        return self.rotor_damping / self.stiffness

    def torque_bias(self, dq: np.ndarray, ddq: np.ndarray, tau_s: np.ndarray) -> np.ndarray:
        """``h_ts = I_m q_l'' + B_m q_l' + tau_s`` (n,) [N m], eq. (16)."""
        return self.rotor_inertia * ddq + self.rotor_damping * dq + tau_s

    def drive_energy(self, q: np.ndarray, qm: np.ndarray, vm: np.ndarray) -> float:
        """Rotor kinetic plus spring potential energy [J]."""
        d = qm - q
        return float(0.5 * vm @ (self.rotor_inertia * vm) + 0.5 * d @ (self.stiffness * d))

    # ------------------------------------------------------ inertial parameters
    def inertial_parameters(self) -> np.ndarray:
        """Stacked link inertial parameters ``P`` (10 n,), Pinocchio's order per body.

        Per body: ``[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]``
        in the joint frame, inertia about the joint-frame origin [kg, kg m, kg m^2].
        """
        return np.concatenate(
            [self.model.inertias[j].toDynamicParameters() for j in range(1, self.model.njoints)]
        )

    def with_inertial_parameters(self, P: np.ndarray) -> FlexibleJointRobot:
        """A copy whose link inertial parameters are ``P`` (10 n,)."""
        P = np.asarray(P, dtype=float)
        if P.shape != (10 * self.n,):
            raise RobotModelError(f"P must have shape ({10 * self.n},), got {P.shape}")
        model = pin.Model(self.model)
        for j in range(1, model.njoints):
            model.inertias[j] = pin.Inertia.FromDynamicParameters(P[10 * (j - 1) : 10 * j])
        return FlexibleJointRobot(
            model,
            self.drives,
            name=self.name,
            source=self.source,
            link_friction_width=self.link_friction_width,
        )

    def with_drives(self, drives: Drives) -> FlexibleJointRobot:
        """A copy with other drives."""
        return FlexibleJointRobot(
            self.model,
            drives,
            name=self.name,
            source=self.source,
            link_friction_width=self.link_friction_width,
        )

    # ------------------------------------------------ friction and torque limits
    def link_friction(self, v: np.ndarray) -> np.ndarray:
        """Link-side friction ``tau_fl = d q' + f_c tanh(q'/w_l)`` (n,) [N m] (URDF values)."""
        return link_friction_torque(
            v, self.link_damping, self.link_coulomb, self.link_friction_width
        )

    def motor_friction(self, vm: np.ndarray) -> np.ndarray:
        """Motor Coulomb + Stribeck friction ``tau_fm(q_m')`` (n,) [N m] (no viscous part)."""
        Fc, _, vs, w = self.motor_friction_arrays  # stribeck_torque with F_s - F_c kept
        return (Fc + self._stribeck_peak * np.exp(-((vm / vs) ** 2))) * np.tanh(vm / w)

    def with_urdf_friction(self, use: bool) -> FlexibleJointRobot:
        """A copy that keeps (True) or zeroes (False) the URDF's link damping and friction."""
        return FlexibleJointRobot(
            self.model,
            self.drives,
            name=self.name,
            source=self.source,
            urdf_friction=use,
            link_friction_width=self.link_friction_width,
        )

    def with_torque_limits(self, limits: TorqueLimits) -> FlexibleJointRobot:
        """A copy whose drives have torque limits (see :func:`flexjoint.saturation.limited_drives`).

        ``limits``: ``"urdf"`` (each joint's URDF ``<limit effort>``, link side),
        a number [N m] for every joint, a ``{joint: N m or None}`` mapping, or None
        (no limits).
        """
        return self.with_drives(limited_drives(self, limits))

    def scaled(
        self,
        link_factors: Sequence[float] | float = 1.0,
        inertia: float = 1.0,
        damping: float = 1.0,
        stiffness: float = 1.0,
    ) -> FlexibleJointRobot:
        """A deliberately wrong copy: link i's 10 inertial parameters times ``link_factors[i]``.

        Drive inertia, damping and stiffness are scaled by the other factors.
        """
        try:
            factors = np.broadcast_to(np.asarray(link_factors, dtype=float), (self.n,))
        except (TypeError, ValueError):
            raise RobotModelError(
                f"link_factors must be a number or {self.n} numbers (one per link), got "
                f"{link_factors!r}"
            ) from None
        P = self.inertial_parameters() * np.repeat(factors, 10)
        return self.with_inertial_parameters(P).with_drives(
            self.drives.scaled(inertia, damping, stiffness)
        )

    # ---------------------------------------------------------------- visuals
    def visual_model(self) -> pin.GeometryModel:
        """Pinocchio visual geometry of the robot (built on demand from its source)."""
        if self.source is None:
            raise RobotModelError("robot has no source to read visuals from; load it from a URDF")
        return build_visual_model(self.source)


__all__ = ["FlexibleJointRobot", "RobotSource", "default_drive"]


def default_drive() -> JointDrive:
    """A generic drive for arms without a sidecar (documented defaults).

    ``I_m = 0.05 kg m^2``, ``B_m = 0.5 N m s/rad``, ``K_s = 5000 N m/rad``.
    """
    return JointDrive(inertia=0.05, damping=0.5, stiffness=5000.0)
