"""The true flexible-joint robot in constrained motion: eqs. (1)-(3) with (8).

State ``x = (q_l, q_l', q_m, q_m')`` (2 n + 2 n_f,): ``q_m``, ``q_m'`` only for the
n_f flexible joints (all n when no joint is rigid: the (4 n,) layout). Link
accelerations and lambda solve the KKT system

``D a - J_c^T lambda = tau - C q' - G``, ``J_c a = -J_c' q' - 2 w Psi' - w^2 Psi``

(Baumgarte stabilisation at rate ``w`` [1/s]), with ``tau = tau_s`` on flexible
joints and ``tau = u - B_m q_l'`` on rigid ones (whose rotor inertia is in ``D``
as the model's armature, docs/rigid_joints.md); flexible rotors follow
``I_m q_m'' + B_m q_m' + tau_s = u`` and ``tau_s = K_s (q_m - q_l)``. With friction
and torque limits (docs/friction.md) the link side has ``tau - tau_fl(q')`` in
place of ``tau``, ``u`` is ``clip(u, -u_max, u_max)`` less the motor friction
``tau_fm`` at the rotor's velocity (``q_m'``, or ``q_l'`` on a rigid joint); without
them the equations above hold exactly.

:meth:`Plant.derivative` is the integrator's hot path. With ``backend="auto"``
(the default) it, :meth:`Plant.advance` (RK4 or dopri5 steps between ticks),
:meth:`Plant.measure` and :meth:`Plant.psi` run in the compiled kernel of
:mod:`flexjoint.native` wherever it covers the robot and constraints. The
Python path: one ``pin.computeAllTerms`` pass (D, C q' + G, joint Jacobians and
the zero-acceleration drift ``J_c' q'``), the constraint rows from that data, and
the KKT solve in C++ (``pin.forwardDynamics``, whose ``data.lambda_c`` is the
lambda above). The tests solve the same system term by term in numpy
(tests/reference/plant.py) and pin all three together to rounding.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flexjoint import native
from flexjoint.exceptions import RobotModelError, SimulationError
from flexjoint.model.saturation import applied_torque
from flexjoint.native.losses import native_losses
from flexjoint.native.schema import MEASUREMENT, Dims
from flexjoint.plant.integrators import (
    ATOL,
    KERNEL_METHODS,
    RTOL,
    KernelIntegrator,
    dopri5_limit_error,
    integrate_interval,
)
from flexjoint.plant.measurement import Measurement, RotorMeasurement
from flexjoint.plant.python_dynamics import PythonDynamics
from flexjoint.plant.state_layout import PlantState, StateLayout
from flexjoint.system.constrained_robot import ConstrainedRobot

#: The step [s] of the central difference that gives lambda' (:meth:`Plant.measure`).
FD_STEP = 1e-6


class Plant(PythonDynamics):
    """The truth: a constrained flexible-joint robot, integrated by the simulator.

    Parameters
    ----------
    system
        The robot and its constraints (the true parameters).
    stabilization
        Baumgarte rate w [1/s] that pulls drift of ``Psi`` back to zero.
    backend
        ``"auto"`` (the compiled kernel of :mod:`flexjoint.native` when it covers this
        robot and constraint, else Python), ``"native"`` (that kernel or
        :class:`~flexjoint.native.NativeUnavailableError`) or ``"python"``. The
        kernel computes :meth:`derivative`, :meth:`measure`, :meth:`constraint_force`,
        :meth:`psi` and :meth:`advance`; it copies the model when the plant is
        built, so later edits of ``system.robot.model`` do not reach it.
    """

    def __init__(
        self, system: ConstrainedRobot, *, stabilization: float = 100.0, backend: str = "auto"
    ) -> None:
        if not isinstance(system, ConstrainedRobot):
            raise SimulationError(
                f"Plant needs a ConstrainedRobot (a robot with its constraints), got {system!r}"
            )
        if not (np.isfinite(stabilization) and stabilization >= 0):
            raise SimulationError(f"stabilization must be finite and >= 0, got {stabilization!r}")
        self.system = system
        self.robot = system.robot
        self.stabilization = float(stabilization)
        self._model = self.robot.model
        self._data = self.robot.model.createData()
        r = self.robot
        self.n, self.kappa, self.layout = r.n, system.kappa, StateLayout(r)
        self.n_flexible, self.size = r.n_flexible, r.state_size
        self._f, self._r = r.flexible_index, r.rigid_index
        self._mixed = r.has_rigid
        self._K = r.stiffness
        self._Bm = r.rotor_damping[self._f]
        self._Bm_rigid = r.rotor_damping[self._r]
        self._Im_inv = 1.0 / r.rotor_inertia[self._f]
        self.torque_limit = r.torque_limit  # (n,) [N m], inf: none
        self._limited = bool(np.any(np.isfinite(self.torque_limit)))
        #: the layout of the kernel's measurement (schema.MEASUREMENT)
        self.measured = MEASUREMENT.layout(Dims(self.n, self.n_flexible, self.kappa))
        self._native: Any = None
        if native.resolve_backend(backend, native.unsupported_reason(system), "this plant"):
            self._native = native.plant_module().Plant(  # type: ignore[union-attr]
                native.native_system(system, align=True),  # faster joints, same outputs
                r.stiffness,
                r.rotor_damping,
                r.rotor_inertia,
                self.stabilization,
                *native.plant_rigid_args(r),
            )
            native_losses(self._native, r)
            self._native.set_layout(self.measured.to_native(native.plant_module()))
        self._integrators: dict[tuple[str, float, float, float, float], Any] = {}

    @property
    def backend(self) -> str:
        """``"native"`` or ``"python"``: what computes the dynamics."""
        return "python" if self._native is None else "native"

    @property
    def kernel(self) -> Any:
        """The compiled plant (``flexjoint._native_kernels.Plant``), or None on Python."""
        return self._native

    def native_loop_reason(self) -> str | None:
        """Why the whole-run native loop cannot stand in for this plant (None: it can).

        It runs the compiled plant's own :meth:`measure_and_psi`, :meth:`advance` and
        :meth:`applied_torque`: a Python plant, a subclass (which declares its own
        reason) or one of those methods set on the object keeps the Python loop.
        """
        if self._native is None or type(self) is not Plant:
            return f"the plant runs in Python (backend {self.backend!r}, {type(self).__name__})"
        patched = [
            f"Plant.{m}"
            for m in ("measure_and_psi", "advance", "applied_torque")
            if m in vars(self)
        ]
        return f"{', '.join(patched)} is replaced (Python runs it)" if patched else None

    def split(self, x: np.ndarray) -> PlantState:
        """Views ``(q, q', q_m, q_m')`` of a state (2 n + 2 n_f,)."""
        return self.layout.split(x)

    def joint_torque(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The torque on the links ``tau`` (n,) [N m] at state ``x`` with input ``u``.

        ``tau_s = K_s (q_m - q_l)`` on flexible joints, ``u - B_m q_l'`` on rigid ones
        (``u`` after the torque limits, less the motor friction: :meth:`_motor_torque`).
        """
        if not self._mixed:
            s = self.split(x)
            return self._K * (s.qm - s.q[self._f])
        return self._joint_torque(x, self._motor_torque(x, u))

    # --------------------------------------------------------------- dynamics
    def link_dynamics(
        self, q: np.ndarray, v: np.ndarray, tau_s: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Link accelerations q_l'' (n,) [rad/s^2] and lambda (kappa,) from the KKT system.

        ``tau_s`` (n,) [N m] is the torque on every link (:meth:`joint_torque`).
        """
        a = np.array(self._accelerations(q, v, tau_s))
        lam = self._data.lambda_c.copy() if self.kappa else np.zeros(0)  # a view into data
        return a, lam

    def derivative(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """State derivative ``x'`` (2 n + 2 n_f,) for input torque ``u`` (n,) [N m]."""
        try:
            if self._native is not None:
                return self._native.derivative(x, u)
            if np.shape(x) != (self.size,) or np.shape(u) != (self.n,):
                raise ValueError("bad shapes")  # numpy would broadcast a (1,) u silently
            return self._derivative_python(x, u)
        except (ValueError, TypeError) as exc:
            raise self._input_error(exc, x, u) from None

    def _input_error(self, exc: Exception, x: Any, u: Any) -> SimulationError:
        """A :class:`SimulationError` for bad ``x`` / ``u`` (the kernel's or numpy's error)."""
        n = self.n
        if np.shape(x) != (self.size,) or np.shape(u) != (n,):
            return SimulationError(
                f"the state must have shape ({self.size},) {self.layout.describe()} and u "
                f"shape ({n},) [N m]; got {np.shape(x)} and {np.shape(u)}"
            )
        return SimulationError(f"cannot evaluate the plant at this state: {exc}")

    def applied_torque(self, u: np.ndarray) -> np.ndarray:
        """The torque the motors apply for a command ``u`` (n,): ``clip(u, -u_max, u_max)``."""
        return applied_torque(u, self.torque_limit) if self._limited else np.array(u, float)

    def advance(
        self,
        x: np.ndarray,
        u: np.ndarray,
        duration: float,
        *,
        method: str = "rk4",
        max_step: float = 1e-4,
        rtol: float = RTOL,
        atol: float = ATOL,
    ) -> np.ndarray:
        """The state (2 n + 2 n_f,) after ``duration`` [s] with ``u`` (n,) [N m] held.

        ``method``, ``max_step`` [s], ``rtol`` and ``atol`` as in
        :func:`~flexjoint.plant.integrators.integrate_interval`; the compiled kernel runs
        ``"rk4"`` and ``"rk8"`` (the same steps, in the same order) and ``"dopri5"`` itself.

        Raises
        ------
        SimulationError
            ``duration`` is negative or not finite, ``max_step`` is not > 0, or the
            shapes of ``x`` / ``u`` are wrong. A zero duration returns a copy of ``x``.
        """
        try:
            duration, max_step = float(duration), float(max_step)
        except (TypeError, ValueError):
            raise SimulationError(
                f"advance needs numbers for duration and max_step [s], got {duration!r} and "
                f"{max_step!r}"
            ) from None
        if not 0.0 <= duration < math.inf:
            raise SimulationError(
                f"advance needs a finite duration >= 0 [s], got {duration!r} (the plant does "
                "not integrate backwards)"
            )
        if not 0.0 < max_step < math.inf:
            raise SimulationError(f"max_step must be finite and > 0 [s], got {max_step!r}")
        if duration == 0.0:
            if np.shape(x) != (self.size,) or np.shape(u) != (self.n,):
                raise self._input_error(ValueError("bad shapes"), x, u)
            return np.array(x, dtype=float)
        if self._native is not None and method in KERNEL_METHODS:
            key = (method, duration, max_step, rtol, atol)
            settings = self._integrators.get(key)
            if settings is None:
                module = native.plant_module()
                of = KernelIntegrator.of(method, duration, max_step, rtol, atol)
                settings = of.to_native(module)
                self._integrators = {key: settings}  # the last one: a run uses one
            y = np.array(x, dtype=float)  # a copy, advanced in place
            try:
                status = self._native.advance(y, u, settings)
            except (ValueError, TypeError) as exc:
                raise self._input_error(exc, x, u) from None
            if status == 2:  # dopri5's step limit, the state still finite
                raise dopri5_limit_error(duration)
            return y
        held = np.array(u, dtype=float)
        return integrate_interval(
            lambda y: self.derivative(y, held),
            x,
            duration,
            method=method,
            max_step=max_step,
            rtol=rtol,
            atol=atol,
        )

    def psi(self, q: np.ndarray) -> np.ndarray:
        """``Psi(q)`` (kappa,) of the constraints."""
        try:
            if self._native is not None:
                return self._native.psi(q)
            return self.system.kinematics(q).psi
        except (ValueError, TypeError, RobotModelError):
            raise SimulationError(
                f"q must have shape ({self.n},) [rad], got {np.shape(q)}"
            ) from None

    def constraint_force(self, x: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        """Lambda (kappa,) at state ``x``.

        It does not depend on ``u`` unless a joint is rigid (its input acts on the
        links directly); then ``u`` (n,) [N m] is needed.
        """
        if np.shape(x) != (self.size,):
            raise self._input_error(ValueError("bad shape"), x, np.zeros(self.n))
        if u is None:
            if self._mixed:
                raise SimulationError(
                    f"constraint_force needs the input u ({self.n},) [N m]: the rigid joints "
                    f"{list(self.robot.rigid_joints)} pass it to the links"
                )
            u = np.zeros(self.n)
        elif np.shape(u) != (self.n,):
            raise SimulationError(f"u must have shape ({self.n},) [N m], got {np.shape(u)}")
        if self._native is not None:
            return self._native.constraint_force(np.asarray(x, dtype=float), np.asarray(u, float))
        s = self.split(x)
        return self.link_dynamics(s.q, s.v, self.joint_torque(x, u))[1]

    def measure(
        self,
        t: float,
        x: np.ndarray,
        u: np.ndarray,
        *,
        rotor: bool = False,
        fd_step: float = FD_STEP,
    ) -> Measurement:
        """Sensor readings (A1) at state ``x`` with input ``u`` held.

        ``lambda'`` is the derivative of lambda along the motion, by a central
        difference of step ``fd_step`` [s] along ``x'``.
        """
        if self._native is not None:  # Psi comes with the kernel's measurement
            return self.measure_and_psi(t, x, u, rotor, fd_step)[0]
        return self._measure_python(t, x, u, rotor, fd_step)

    def measure_and_psi(
        self, t: float, x: np.ndarray, u: np.ndarray, rotor: bool = False, fd_step: float = FD_STEP
    ) -> tuple[Measurement, np.ndarray]:
        """:meth:`measure` and ``Psi(q)`` (kappa,) at ``x`` (the simulator logs both)."""
        n, nf = self.n, self.n_flexible
        if self._native is not None:
            try:
                y = self._native.measure(x, u, fd_step)  # the MEASUREMENT schema
            except (ValueError, TypeError) as exc:
                raise self._input_error(exc, x, u) from None
            m = self.measured
            head = (t, x[:n].copy(), x[n : 2 * n].copy(), y[m["tau_s"]], y[m["dtau_s"]])
            if rotor:
                qm, vm = x[2 * n : 2 * n + nf].copy(), x[2 * n + nf :].copy()
                return RotorMeasurement(*head, y[m["lam"]], y[m["dlam"]], qm, vm), y[m["psi"]]
            return Measurement(*head, y[m["lam"]], y[m["dlam"]]), y[m["psi"]]
        return self._measure_python(t, x, u, rotor, fd_step), self.psi(x[:n])

    def _measure_python(
        self, t: float, x: np.ndarray, u: np.ndarray, rotor: bool, fd_step: float
    ) -> Measurement:
        """:meth:`measure` on the Python path."""
        n = self.n
        if np.shape(x) != (self.size,) or np.shape(u) != (n,):
            raise self._input_error(ValueError("bad shapes"), x, u)
        s = self.split(x)
        K, f = self.robot.stiffness, self._f
        tau_s = K * (s.qm - s.q[f])
        xd = self.derivative(x, u)
        # the multiplier of the solve just done at x
        lam = self._data.lambda_c.copy() if self.kappa else np.zeros(0)
        dlam = (
            self.constraint_force(x + fd_step * xd, u) - self.constraint_force(x - fd_step * xd, u)
        ) / (2 * fd_step)
        args = (t, s.q.copy(), s.v.copy(), tau_s, K * (s.vm - s.v[f]), lam, dlam)
        if rotor:
            return RotorMeasurement(*args, qm=s.qm.copy(), dqm=s.vm.copy())
        return Measurement(*args)

    def energy(self, x: np.ndarray) -> float:
        """Total mechanical energy [J]: links (kinetic + gravity), rotors, springs.

        The rigid joints' rotors are in the links' kinetic energy (armature).
        """
        s = self.split(x)
        r = self.robot
        return (
            r.kinetic_energy(s.q, s.v) + r.potential_energy(s.q) + r.drive_energy(s.q, s.qm, s.vm)
        )

    def state(
        self,
        q: np.ndarray,
        v: np.ndarray | None = None,
        qm: np.ndarray | None = None,
        vm: np.ndarray | None = None,
        *,
        tol: float = 1e-8,
    ) -> np.ndarray:
        """A checked initial state (2 n + 2 n_f,).

        ``q`` must lie on the constraint (see :meth:`ConstrainedRobot.project`).
        Defaults: ``v = 0``; ``q_m = q + K_s^-1 G(q)`` (springs at static gravity
        equilibrium, so lambda starts near 0); ``q_m' = v``. ``qm`` and ``vm`` are
        (n_f,): the flexible joints' rotors.

        Raises
        ------
        OffConstraintError
            ``q`` is off the constraint or ``v`` leaves it.
        SingularConstraintError
            The constraint Jacobian has lost rank at ``q`` (e.g. elbow straight on a
            circle of radius ``l1 + l2``).
        """
        r = self.robot
        q = r.check_q(q, "q")
        v = np.zeros(self.n) if v is None else r.check_q(v, "v")
        self.system.check_on_constraint(q, v, tol=tol)
        self.system.L(q)  # raises SingularConstraintError where the KKT system is singular
        f = self._f
        if qm is None:
            qm = q[f] + r.gravity(q)[f] / r.stiffness
        if vm is None:
            vm = v[f].copy()
        return np.concatenate([q, v, self.layout.rotor(qm, "qm"), self.layout.rotor(vm, "vm")])

    def check_state(self, x: np.ndarray) -> np.ndarray:
        """Return ``x`` as a (2 n + 2 n_f,) float array or raise."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.size,):
            raise SimulationError(
                f"state must have shape ({self.size},) {self.layout.describe()}, got {x.shape}"
            )
        return x


__all__ = ["FD_STEP", "Plant", "PlantState"]
