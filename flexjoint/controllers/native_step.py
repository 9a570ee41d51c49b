"""The compiled controller step behind the controllers' ``backend`` option.

:class:`NativeStep` keeps a copy of a motion stage (its model, partition and the
arrays of its :meth:`~flexjoint.controllers.stages.MotionStage.native_spec`) and
of the torque stage in ``flexjoint._native_kernels`` and runs one tick of
:class:`~flexjoint.controllers.two_stage.TwoStageController` or
:class:`~flexjoint.controllers.rigid.RigidBaselineController` per call, with
``"difference"`` derivatives or, for the two-stage controller, the model's
(``"model"``, ``"model-backward"``: the chain rule through the model at two jets,
``TwoStageController._model_derivatives``). Like the Python step it is a function
of the controller state: ``(measurement, state) -> (output, next state)``; the
kernel keeps no run state (the adaptive stage's inertias there are a cache of the
``P_hat`` it is given).
The Python step stays the reference; the tests pin the two together.

The copy is taken at ``reset()``: change a stage's model, gains or drives, then
call ``reset()``. The kernel evaluates ``q_d^1(t)`` itself, by the same formula, for a
plain :class:`~flexjoint.controllers.trajectories.Polynomial` or
:class:`~flexjoint.controllers.trajectories.Spline` (its Taylor pieces) under a reference whose
``motion`` is :meth:`ConstrainedReference.motion` (a ConstrainedReference or a
:class:`~flexjoint.taskspace.TaskSpaceReference`); any other
:class:`~flexjoint.controllers.trajectories.Trajectory` is evaluated in Python each tick.
``lambda_d(t)`` is always the reference's ``force(t)``, in Python (at the tick, and at
the two jets of the model's derivatives).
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
from flexjoint.native.schema import EXTRAS, MEMORY, OUTPUT, Dims
from flexjoint.plant.measurement import Measurement, RotorMeasurement

#: The kernels' ``Derivatives`` member of each ``derivatives=`` (control_laws.hpp).
DERIVATIVE_CODES: dict[str, str] = {
    "difference": "DIFFERENCE",
    "model": "MODEL",
    "model-backward": "MODEL_BACKWARD",
}


def native_reason(
    motion: MotionStage,
    torque: TorqueStage | None = None,
    derivatives: str = "difference",
) -> str | None:
    """Why the kernel cannot reproduce this controller's step (None when it can).

    A stage runs natively when its ``native_spec()`` names a kernel (the built-in
    stages do, for their exact classes: a subclass may change any method), on a
    constrained robot that :func:`flexjoint.native.unsupported_reason` accepts;
    ``"model"`` and ``"model-backward"`` derivatives need a torque stage.
    """
    if derivatives not in DERIVATIVE_CODES:
        return f"derivatives={derivatives!r} has no kernel (it has {list(DERIVATIVE_CODES)})"
    if derivatives != "difference" and torque is None:
        return f"derivatives={derivatives!r} needs a torque stage"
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
    derivatives, jet_step
        The two-stage controller's source of ``tau_sd'``, ``tau_sd''`` and its jet step
        h [s] (:class:`~flexjoint.controllers.two_stage.TwoStageController`).
    """

    def __init__(
        self,
        motion: MotionStage,
        torque: TorqueStage | None,
        period: float,
        rotor_feedback: bool = False,
        derivatives: str = "difference",
        jet_step: float = 2e-4,
    ) -> None:
        self.motion = motion
        self.torque = torque
        self.period = float(period)
        self.rotor_feedback = bool(rotor_feedback)
        self.derivatives = derivatives
        self.jet_step = float(jet_step)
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
            if self.derivatives != "difference":
                code = member("Derivatives", DERIVATIVE_CODES[self.derivatives])
                kernel.set_derivatives(code, self.jet_step)
        #: The model derivatives' jet offsets s_1, s_2 [s] (the kernel's jet_offset), or ().
        self.jet_offsets: tuple[float, ...] = (
            (kernel.jet_offset(0), kernel.jet_offset(1)) if self.derivatives != "difference" else ()
        )
        self._kernel = kernel
        self._r, self._ndu = int(kernel.parameters), int(kernel.robust_terms)
        self.robust, self.adaptive = self._ndu > 0, self._r > 0
        dims = self.dims
        #: the blocks of the kernel's step: OUTPUT, EXTRAS, then the next MEMORY (schema.py)
        self.layouts = (OUTPUT.layout(dims), EXTRAS.layout(dims), MEMORY.layout(dims))
        kernel.set_layouts(*(layout.to_native(module) for layout in self.layouts))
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
        jets = None
        if self.jet_offsets:  # lambda_d (and q_d^1 if Python's) at the jets
            s = self.jet_offsets
            python_ref = self.reference_kind is None
            jets = (
                ref.force(t + s[0]),
                ref.force(t + s[1]),
                ref.motion(t + s[0]) if python_ref else None,
                ref.motion(t + s[1]) if python_ref else None,
            )
        try:
            out = kernel.step(
                m,
                ref.motion(t) if self.reference_kind is None else None,
                lam_d,
                state.z,
                state.P_hat,
                state.tau_sd_prev,
                state.tau_sd_dot_prev,
                jets,
            )
        except (ValueError, TypeError) as exc:  # the kernel's shape checks
            system = self.motion.system
            raise ControllerError(
                f"the measurement does not fit this controller ({system.n} joints, "
                f"{system.kappa} constraint rows): {exc}"
            ) from None
        if out is None:
            return None
        output, extras, memory = self.layouts
        a, b = output.width, output.width + extras.width
        nxt = out[b:]
        nxt.setflags(write=False)  # the state's views are read-only; the output stays writable
        tau = out[output["tau_sd"]]
        logged = extras.unpack(out[a:b])
        if not self.two_stage:
            new = ControllerState.of_kernel(nxt[memory["z"]], state.P_hat, None, None)
            return ControlOutput(tau, tau, None, lam_d, logged), new
        P_hat = nxt[memory["P_hat"]] if self.adaptive else None
        prev, d1 = nxt[memory["tau_sd_prev"]], nxt[memory["tau_sd_dot_prev"]]
        new = ControllerState.of_kernel(nxt[memory["z"]], P_hat, prev, d1)
        return ControlOutput(out[output["u"]], tau, None, lam_d, logged), new


__all__ = ["NativeStep", "native_reason"]
