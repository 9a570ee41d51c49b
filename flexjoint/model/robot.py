"""Flexible-joint robots: a Pinocchio link model plus one drive per joint.

Link dynamics of eq. (1) -- ``D(q)``, ``C(q, q')`` (Christoffel form, so that
``D' - 2C`` is skew), ``G(q)`` -- come from Pinocchio; rotor-side terms of (2)
and the torque-level form (16) come from the drives.

Rigid joints (drives without a spring, docs/rigid_joints.md): the rotor inertia
of a rigid joint is the Pinocchio ``armature`` of the robot's model, so ``D(q)``,
RNEA, ABA and the kinetic energy include it; its rotor damping acts on the joint
velocity. Arrays of the springs (``stiffness``, ``torque_inertia``,
``torque_damping``, ``tau_s``) have one entry per **flexible** joint (n_f,), in
joint order; ``rotor_inertia`` and ``rotor_damping`` have one per joint (n,).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import DriveError, RobotModelError
from flexjoint.model.drives import Drives, JointDrive
from flexjoint.model.errors import UnknownNameError
from flexjoint.model.friction import LINK_WIDTH, link_friction_torque, setup_friction
from flexjoint.model.joints import revolute_model
from flexjoint.model.saturation import TorqueLimits, limited_drives
from flexjoint.model.sources import RobotSource, build_visual_model
from flexjoint.model.validation import joint_arrays


class FlexibleJointRobot:
    """A serial arm with a drive on every joint: flexible (with a spring) or rigid.

    Parameters
    ----------
    model
        Pinocchio model with only 1-dof joints (revolute, continuous or
        prismatic); it is copied, never modified. Continuous (unbounded
        revolute) joints become revolute joints without a limit whose
        coordinate is the angle [rad] (:func:`flexjoint.model.joints.revolute_model`).
    drives
        One :class:`~flexjoint.model.drives.JointDrive` for every joint of ``model``
        (``stiffness=None``: a rigid joint). The copy's ``armature`` becomes the
        rotor inertia of the rigid joints (0 on flexible joints), replacing any
        armature the given model had.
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
        (:data:`flexjoint.model.friction.LINK_WIDTH`; docs/friction.md).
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
        ds = [drives[name] for name in self.joint_names]
        #: (n,) link-side rotor inertia I_m [kg m^2] and damping B_m [N m s/rad] of every joint.
        self.rotor_inertia = np.array([d.inertia for d in ds])
        self.rotor_damping = np.array([d.damping for d in ds])
        #: (n,) bool: True where the joint has a spring.
        self.flexible: np.ndarray = drives.flexible(self.joint_names)
        self.flexible.setflags(write=False)
        #: (n_f,) index in q of each flexible joint, and (n - n_f,) of each rigid one.
        self.flexible_index = np.flatnonzero(self.flexible)
        self.rigid_index = np.flatnonzero(~self.flexible)
        #: (n_f,) spring stiffness K_s [N m/rad] of the flexible joints.
        self.stiffness = drives.stiffness(self.joint_names)
        # the rigid rotors ride on their joints: Pinocchio adds armature to D (crba, aba, rnea, KE)
        self.model.armature = np.where(self.flexible, 0.0, self.rotor_inertia)
        self.data = self.model.createData()
        self._links: tuple[pin.Model, pin.Data] | None = None  # without armature, on demand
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

    @property
    def n_flexible(self) -> int:
        """Number of flexible joints n_f (joints with a spring and a rotor state)."""
        return int(self.flexible_index.size)

    @property
    def flexible_joints(self) -> tuple[str, ...]:
        """Names of the flexible joints, in joint order."""
        return tuple(self.joint_names[i] for i in self.flexible_index)

    @property
    def rigid_joints(self) -> tuple[str, ...]:
        """Names of the rigid joints (no spring), in joint order."""
        return tuple(self.joint_names[i] for i in self.rigid_index)

    @property
    def has_rigid(self) -> bool:
        """Whether any joint is rigid."""
        return bool(self.rigid_index.size)

    @property
    def state_size(self) -> int:
        """Size of the plant state ``(q, q', q_m, q_m')``: 2 n + 2 n_f."""
        return 2 * self.n + 2 * self.n_flexible

    def require_flexible(self, joints: Sequence[int], what: str) -> None:
        """Raise a :class:`DriveError` if any joint index in ``joints`` is rigid.

        ``what`` names the controller part that asks for the spring torque.
        """
        rigid = [self.joint_names[i] for i in joints if not self.flexible[i]]
        if rigid:
            raise DriveError(
                f"{what} asks for the spring torque of joints {rigid}, but they are rigid "
                f"(a rigid joint whose spring torque a controller asks for); the flexible "
                f"joints are {list(self.flexible_joints)}"
            )

    def __repr__(self) -> str:
        return (
            f"FlexibleJointRobot(name={self.name!r}, n={self.n}, joints={list(self.joint_names)})"
        )

    def frame_id(self, name: str | int) -> int:
        """Index of a frame by name or index (``"name@parent_joint"`` for a name used twice).

        See :func:`flexjoint.model.validation.resolve_frame` for the forms and errors.
        """
        from flexjoint.model.validation import resolve_frame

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
        """Link inertia matrix ``D(q)`` (n, n) [kg m^2], symmetric (Pinocchio CRBA).

        It includes the rigid joints' rotor inertia on the diagonal (armature).
        """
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
        """Kinetic energy of the links and of the rigid joints' rotors [J].

        The rotors' ``1/2 I_m q'^2`` is added here: Pinocchio's ``computeKineticEnergy``
        counts the armature for some joint types only (RX but not RevoluteUnaligned).
        """
        if not self.has_rigid:
            return float(pin.computeKineticEnergy(self.model, self.data, q, v))
        if self._links is None:
            links = pin.Model(self.model)
            links.armature = np.zeros(self.n)
            self._links = (links, links.createData())
        arm = np.asarray(self.model.armature)
        link_energy = pin.computeKineticEnergy(self._links[0], self._links[1], q, v)
        return float(link_energy + 0.5 * v @ (arm * v))

    # ----------------------------------------------------- drives (2), (3), (16)
    def spring_torque(self, q: np.ndarray, qm: np.ndarray) -> np.ndarray:
        """``tau_s = K_s (q_m - q_l)`` (n_f,) [N m], eq. (3).

        ``q`` is (n,) (all joints), ``qm`` (n_f,) (the flexible rotors).
        """
        return self.stiffness * (qm - q[self.flexible_index])

    @property
    def joint_stiffness(self) -> np.ndarray:
        """K_s (n,) [N m/rad] of every joint, ``inf`` on a rigid one (no spring)."""
        K = np.full(self.n, np.inf)
        K[self.flexible_index] = self.stiffness
        return K

    @property
    def torque_inertia(self) -> np.ndarray:
        """Diagonal of ``I_ts = I_m K_s^-1`` (n_f,) [kg m^2 rad/(N m)], eq. (16)."""
        return self.rotor_inertia[self.flexible_index] / self.stiffness

    @property
    def torque_damping(self) -> np.ndarray:
        """Diagonal of ``B_ts = B_m K_s^-1`` (n_f,) [s], eq. (16)."""
        return self.rotor_damping[self.flexible_index] / self.stiffness

    def torque_bias(self, dq: np.ndarray, ddq: np.ndarray, tau_s: np.ndarray) -> np.ndarray:
        """``h_ts = I_m q_l'' + B_m q_l' + tau_s`` (n_f,) [N m], eq. (16).

        ``dq``, ``ddq`` are (n,) or already (n_f,); ``tau_s`` is (n_f,).
        """
        f = self.flexible_index
        if np.shape(dq)[-1:] == (self.n,) and self.n != self.n_flexible:
            dq, ddq = dq[..., f], ddq[..., f]
        return self.rotor_inertia[f] * ddq + self.rotor_damping[f] * dq + tau_s

    def drive_energy(self, q: np.ndarray, qm: np.ndarray, vm: np.ndarray) -> float:
        """Flexible rotors' kinetic plus spring potential energy [J].

        ``qm``, ``vm`` are (n_f,). The rigid rotors' kinetic energy is in
        :meth:`kinetic_energy` (their inertia is the model's armature).
        """
        f = self.flexible_index
        d = qm - q[f]
        return float(0.5 * vm @ (self.rotor_inertia[f] * vm) + 0.5 * d @ (self.stiffness * d))

    def rigid_damping_torque(self, dq: np.ndarray) -> np.ndarray:
        """``B_m q'`` on the rigid joints, 0 on flexible ones (n,) [N m]."""
        return np.where(self.flexible, 0.0, self.rotor_damping) * dq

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
        """A copy whose drives have torque limits (:func:`~.saturation.limited_drives`).

        ``limits``: ``"urdf"`` (each joint's URDF ``<limit effort>``, link side),
        a number [N m] for every joint, one per joint (a sequence, in joint order),
        a ``{joint: N m or None}`` mapping, or None (no limits).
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

    ``I_m = 0.05 kg m^2``, ``B_m = 0.5 N m s/rad``, ``K_s = 5000 N m/rad``
    (:data:`flexjoint.model.generic_drives.GENERIC`; arms without drives get it scaled to
    the arm, :func:`flexjoint.model.generic_drives.generic_drives`).
    """
    from flexjoint.model.generic_drives import GENERIC

    return GENERIC
