"""References on the constraint: ``q_d^1(t)`` for the independent joints and ``lambda_d(t)``."""

from __future__ import annotations

from typing import Any

import numpy as np

from flexjoint.controllers.errors import TrajectoryError
from flexjoint.controllers.trajectories import Trajectory
from flexjoint.exceptions import ConstraintError
from flexjoint.system.constrained_robot import ConstrainedRobot


class ConstrainedReference:
    """Desired motion ``q_d^1(t)`` (n - kappa) and force ``lambda_d(t)`` (kappa) on a constraint.

    Parameters
    ----------
    system
        The constrained robot whose partition the reference follows (the
        controller's model; only its kinematics are used).
    trajectory
        Trajectory of dimension n - kappa for ``q^1`` [rad].
    lam_d
        Desired multipliers: a constant (kappa,), a :class:`Trajectory` of dimension
        kappa, or a force profile: a :class:`~flexjoint.taskspace.ForceProfile` or any
        callable ``t [s] -> lambda_d`` (a number or (kappa,)), checked at t = 0 and
        evaluated each tick. Units of the constraint's multiplier ([N] for a Plane).
    q_guess
        A configuration near the start, to seed ``sigma`` for ``q_d^2``.
    check_samples
        The trajectory is checked at this many times over ``check_duration``
        [s]: every sample must map onto the constraint by ``sigma``.
    """

    def __init__(
        self,
        system: ConstrainedRobot,
        trajectory: Trajectory,
        lam_d: Any,
        *,
        q_guess: np.ndarray | None = None,
        check_duration: float | None = None,
        check_samples: int = 101,
    ) -> None:
        if not isinstance(trajectory, Trajectory):
            raise TrajectoryError(
                "trajectory must be a flexjoint Trajectory (Polynomial, Spline), got "
                f"{trajectory!r}"
            )
        if trajectory.dim != system.n_free:
            raise TrajectoryError(
                f"trajectory has dimension {trajectory.dim}, but {system.n_free} independent "
                f"joints {system.independent.tolist()} need one entry each"
            )
        self.system = system
        self.trajectory = trajectory
        self._lam_fn: Any = None
        constant = getattr(lam_d, "constant_value", None)  # a constant ForceProfile
        if constant is not None:
            lam_d = constant
        if isinstance(lam_d, Trajectory):
            if lam_d.dim != system.kappa:
                raise TrajectoryError(f"lam_d trajectory must have dimension {system.kappa}")
            self._lam_traj: Trajectory | None = lam_d
            self._lam_const = np.zeros(system.kappa)
        elif callable(lam_d):
            self._lam_traj = None
            self._lam_const = np.zeros(system.kappa)
            self._lam_fn = lam_d
            self.force(0.0)  # the profile's shape and values, named at t = 0
        else:
            arr = _force_vector(lam_d, system.kappa, "lam_d")
            self._lam_traj = None
            self._lam_const = arr
        q0 = system.robot.neutral() if q_guess is None else system.robot.check_q(q_guess, "q_guess")
        self._q2_guess = q0[system.dependent].copy()
        self._q2_start = self._q2_guess.copy()
        duration = check_duration if check_duration is not None else _duration(trajectory)
        guess = self._q2_guess.copy()
        for t in np.linspace(0.0, duration, check_samples):
            q1 = trajectory.evaluate(float(t))[0]
            try:
                guess = system.sigma(q1, guess)
            except ConstraintError as exc:
                raise TrajectoryError(
                    f"the reference leaves the constraint's reachable set at t = {t:.3f} s "
                    f"(q1_d = {np.round(q1, 4).tolist()}): {exc}"
                ) from None
        self._q2_start = system.sigma(trajectory.evaluate(0.0)[0], self._q2_start)
        self.reset()

    def reset(self) -> None:
        """Restart the warm start of ``sigma``."""
        self._q2_guess = self._q2_start.copy()

    def motion(self, t: float) -> np.ndarray:
        """``q_d^1`` and derivatives 1..4 at t, shape (5, n - kappa)."""
        return self.trajectory.evaluate(t)

    def force(self, t: float) -> np.ndarray:
        """``lambda_d(t)`` (kappa,)."""
        if self._lam_fn is not None:
            return self._profile(t)
        if self._lam_traj is None:
            return self._lam_const
        return self._lam_traj.evaluate(t)[0]

    def _profile(self, t: float) -> np.ndarray:
        """The force profile's value at t as (kappa,), or a TrajectoryError naming it."""
        value = self._lam_fn(t)
        return _force_vector(
            value, self.system.kappa, f"the force profile's value at t = {t:.6g} s"
        )

    def kernel_motion(self) -> dict[str, Any] | None:
        """The trajectory's kernel form when a kernel may stand in for :meth:`motion`.

        :meth:`~flexjoint.controllers.trajectories.Trajectory.kernel_form`; None when Python
        evaluates it (a trajectory without a kernel form, or ``motion`` replaced by a subclass).
        """
        if type(self).motion is not ConstrainedReference.motion:
            return None
        return self.trajectory.kernel_form()

    def kernel_force(self) -> Trajectory | np.ndarray | None:
        """``lambda_d`` as the kernels take it, or None where Python evaluates it.

        The constant (kappa,) [N] or the force
        :class:`~flexjoint.controllers.trajectories.Trajectory` (evaluated at the ticks
        before a run); None for a Python function of t or a replaced :meth:`force`.
        """
        if self._lam_fn is not None or type(self).force is not ConstrainedReference.force:
            return None
        return self._lam_const if self._lam_traj is None else self._lam_traj

    def full_configuration(self, t: float) -> np.ndarray:
        """Desired ``q_d = [q_d^1; sigma(q_d^1)]`` (n,) at t (for logs and views)."""
        return self.full_configurations(np.array([t]))[0]

    def full_configurations(self, times: np.ndarray) -> np.ndarray:
        """:meth:`full_configuration` at each of ``times`` (N,) [s], in order: (N, n) [rad].

        One :meth:`ConstrainedRobot.sigma_path` call (each ``q_d^2`` warm-starts the next).
        """
        times = np.asarray(times, dtype=float).reshape(-1)
        system = self.system
        Q1 = self.trajectory.positions(times)
        Q = np.empty((times.size, system.n))
        Q[:, system.independent] = Q1
        if times.size and system.kappa:
            Q2 = system.sigma_path(Q1, self._q2_guess)
            Q[:, system.dependent] = Q2
            self._q2_guess = Q2[-1].copy()
        return Q


def _duration(trajectory: Trajectory) -> float:
    if hasattr(trajectory, "duration"):
        return float(trajectory.duration)
    times = getattr(trajectory, "times", None)
    return float(times[-1]) if times is not None else 1.0


__all__ = ["ConstrainedReference"]


def _force_vector(value: Any, kappa: int, what: str) -> np.ndarray:
    """``value`` as a finite (kappa,) vector of multipliers, else a TrajectoryError naming it."""
    try:
        arr = np.asarray(value, dtype=float)
        if arr.shape != (kappa,):
            arr = np.broadcast_to(arr, (kappa,)).copy()
    except (TypeError, ValueError):
        raise TrajectoryError(
            f"{what} must be a number or {kappa} numbers (one per constraint row), got {value!r}"
        ) from None
    if not np.all(np.isfinite(arr)):
        raise TrajectoryError(f"{what} must be finite, got {value!r}")
    return arr
