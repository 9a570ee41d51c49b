"""The compiled controller step behind the controllers' ``backend`` option.

:class:`NativeStep` keeps a copy of a motion stage (its model, partition and the
arrays of its :meth:`~flexjoint.controllers.stages.MotionStage.native_spec`) and
of the torque stage in ``flexjoint._native_kernels`` and runs one tick of
:class:`~flexjoint.controllers.two_stage.TwoStageController` (``"difference"``
derivatives) or :class:`~flexjoint.controllers.rigid.RigidBaselineController`
per call. Like the Python step it is a function of the controller state:
``(measurement, state) -> (output, next state)``; the kernel keeps no run state
(the adaptive stage's inertias there are a cache of the ``P_hat`` it is given).
The Python step stays the reference; the tests pin the two together.

The copy is taken at ``reset()``: change a stage's model, gains or drives, then
call ``reset()``. The kernel evaluates ``q_d^1(t)`` itself, by the same formula, for a
plain :class:`~flexjoint.controllers.trajectories.Polynomial` or
:class:`~flexjoint.controllers.trajectories.Spline` (its Taylor pieces) under a reference whose
``motion`` is :meth:`ConstrainedReference.motion` (a ConstrainedReference or a
:class:`~flexjoint.taskspace.TaskSpaceReference`); any other
:class:`~flexjoint.controllers.trajectories.Trajectory` is evaluated in Python each tick.
``lambda_d(t)`` is always the reference's ``force(t)``, in Python.
"""

from __future__ import annotations

from typing import Any

from flexjoint import native
from flexjoint.controllers.base import ControlOutput
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.stages import MotionStage, TorqueStage
from flexjoint.controllers.state import ControllerState
from flexjoint.exceptions import ControllerError
from flexjoint.native.codes import member
from flexjoint.native.schema import Dims
from flexjoint.plant.measurement import Measurement, RotorMeasurement


def native_reason(
    motion: MotionStage,
    torque: TorqueStage | None = None,
    derivatives: str = "difference",
) -> str | None:
    """Why the kernel cannot reproduce this controller's step (None when it can).

    A stage runs natively when its ``native_spec()`` names a kernel (the built-in
    stages do, for their exact classes: a subclass may change any method), with
    ``"difference"`` derivatives, on a constrained robot that
    :func:`flexjoint.native.unsupported_reason` accepts.
    """
    if derivatives != "difference":
        return f"derivatives={derivatives!r} runs in Python only (the kernel has 'difference')"
    for stage in (motion, torque):
        if stage is not None and stage.native_spec() is None:
            return (
                f"{type(stage).__name__} has no native kernel (its native_spec() is None; "
                "subclasses and your own stages run in Python)"
            )
    return native.unsupported_reason(motion.system)


class NativeStep:
    """One controller's compiled step.

    Parameters
    ----------
    motion
        The motion stage (its ``native_spec()`` is not None).
    torque
        The torque stage, or None for the rigid baseline (``u = tau_sd``).
    period
        Control period T [s].
    rotor_feedback
        Rigid baseline only: feed ``q_m, q_m'`` as "q" (else ``q_l, q_l'``).
    """

    def __init__(
        self,
        motion: MotionStage,
        torque: TorqueStage | None,
        period: float,
        rotor_feedback: bool = False,
    ) -> None:
        self.motion = motion
        self.torque = torque
        self.period = float(period)
        self.rotor_feedback = bool(rotor_feedback)
        self._kernel: Any = None

    def build(self) -> None:
        """(Re)build the kernel from the stages' ``native_spec()``."""
        module = native.loader.require_control_module()
        motion, torque = self.motion, self.torque
        spec = motion.native_spec()
        assert spec is not None  # native_reason checked it
        kernel = module.Controller(
            native.system_description(motion.system).to_native(module),
            member("MotionKind", spec.kind),
            self.rotor_feedback,
            self.period,
            dict(spec.arrays),
        )
        self.two_stage = torque is not None
        if torque is not None:
            tspec = torque.native_spec()
            assert tspec is not None
            arrays = dict(tspec.arrays)
            # rigid joints (docs/rigid_joints.md): the torque law acts on the flexible ones
            arrays.setdefault("flexible", [int(i) for i in torque.robot.flexible_index])
            arrays.setdefault("B_m_rigid", motion.robot.rotor_damping)
            kernel.set_torque(member("TorqueLaw", tspec.kind), arrays)
        o = kernel.layout()
        self._u, self._tau, self._d1, self._d2 = (slice(o[i], o[i] + kernel.n) for i in range(4))
        self._z0, self._du, self._P0 = slice(o[4], o[5]), slice(o[5], o[6]), slice(o[6], o[7])
        # the next state: a block of its own (made read-only), z, P_hat, tau_sd, tau_sd'
        self._next = o[7]
        self._z1, self._P1, self._tau1, self._d11 = (
            slice(o[i] - o[7], o[i + 1] - o[7]) for i in range(7, 11)
        )
        self.robust = o[6] > o[5]
        self.adaptive = kernel.parameters > 0
        self._kernel = kernel
        self._r, self._ndu = int(kernel.parameters), o[6] - o[5]
        self._reference: ConstrainedReference | None = None
        self._trajectory: Any = None
        self.reference_kind: str | None = None

    @property
    def kernel(self) -> Any:
        """The compiled controller (``flexjoint._native_kernels.Controller``), its reference set.

        The kernel evaluates ``q_d^1(t)`` itself where the reference declares a
        :meth:`~flexjoint.controllers.reference.ConstrainedReference.kernel_motion`.
        """
        ref = self.motion.reference
        if ref is not self._reference or ref.trajectory is not self._trajectory:
            self._configure_reference()
        return self._kernel

    @property
    def dims(self) -> Dims:
        """The sizes of this step's schemas (:mod:`flexjoint.native.schema`)."""
        system = self.motion.system
        nf = system.robot.n_flexible if self.torque is not None else system.n
        return Dims(system.n, nf, system.kappa, self._r, self._ndu, self.two_stage)

    def loop_reason(self) -> str | None:
        """Why the whole-run loop cannot run this step's reference in C++ (None: it can)."""
        ref = self.motion.reference
        if ref.kernel_motion() is None:
            return (
                f"the reference ({type(ref).__name__} of a {type(ref.trajectory).__name__}) is "
                "evaluated in Python (the kernel has a plain Polynomial or Spline)"
            )
        if ref.kernel_force() is None:
            return (
                "lambda_d is a Python function of t (a force trajectory or constant runs natively)"
            )
        return None

    def _configure_reference(self) -> None:
        ref = self.motion.reference
        self._reference, self._trajectory = ref, ref.trajectory
        form = ref.kernel_motion()
        #: "polynomial" or "spline": the kernel evaluates q_d^1(t); None: Python does
        self.reference_kind = None if form is None else str(form["kind"])
        if form is not None and form["kind"] == "polynomial":
            self._kernel.set_polynomial(form["rows"], form["start"], form["goal"], form["duration"])
        elif form is not None:
            self._kernel.set_spline(
                form["breaks"], form["taylor"], form["first"], form["last"], form["t0"], form["t1"]
            )

    def step(
        self, m: Measurement, state: ControllerState
    ) -> tuple[ControlOutput, ControllerState] | None:
        """One tick from ``state``: the output and the next state.

        None where the kernel finds ``dPsi/dq^2`` singular: then the owner's Python
        step runs this tick (it raises the Python
        :class:`~flexjoint.system.errors.SingularConstraintError`, or, at the edge of
        the test, computes what Python computes).
        """
        if self.rotor_feedback and not isinstance(m, RotorMeasurement):
            raise ControllerError("rotor feedback needs a RotorMeasurement (q_m, q_m')")
        kernel, ref = self.kernel, self.motion.reference
        t = m.t
        lam_d = ref.force(t)
        try:
            out = kernel.step(
                m,
                ref.motion(t) if self.reference_kind is None else None,
                lam_d,
                state.z,
                state.P_hat,
                state.tau_sd_prev,
                state.tau_sd_dot_prev,
            )
        except (ValueError, TypeError) as exc:  # the kernel's shape checks
            system = self.motion.system
            raise ControllerError(
                f"the measurement does not fit this controller ({system.n} joints, "
                f"{system.kappa} constraint rows): {exc}"
            ) from None
        if out is None:
            return None
        nxt = out[self._next :]
        nxt.setflags(write=False)  # the state's views are read-only; the output stays writable
        tau = out[self._tau]
        z0 = out[self._z0]
        if not self.two_stage:
            new = ControllerState.of_kernel(nxt[self._z1], state.P_hat, None, None)
            return ControlOutput(tau, tau, None, lam_d, {"z": z0}), new
        extras = {"z": z0, "tau_sd_dot": out[self._d1], "tau_sd_ddot": out[self._d2]}
        if self.robust:
            extras["delta_u"] = out[self._du]
        P_hat = None
        if self.adaptive:
            extras["P_hat"] = out[self._P0]
            P_hat = nxt[self._P1]
        new = ControllerState.of_kernel(nxt[self._z1], P_hat, nxt[self._tau1], nxt[self._d11])
        return ControlOutput(out[self._u], tau, None, lam_d, extras), new


__all__ = ["NativeStep", "native_reason"]
