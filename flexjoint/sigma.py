"""``q^2 = sigma(q^1)``: the dependent joints on the constraint, eq. (10), by Newton's method.

:class:`SigmaSolver` is a part of :class:`~flexjoint.reduced.ConstrainedRobot`:
``sigma`` and ``project`` for one configuration, ``sigma_path`` along many (each
warm-starting the next). The Newton steps run in the compiled kernel of
:mod:`flexjoint.native` when it covers the robot and constraints, else in Python
(:meth:`SigmaSolver._sigma_python`, the reference); both take the same steps.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np

from .exceptions import ConstraintError, SingularConstraintError, UnreachableConstraintError

if TYPE_CHECKING:
    from .reduced import ConstrainedRobot
    from .robot import FlexibleJointRobot


class SigmaSolver:
    """Newton's method for ``Psi(q^1, q^2) = 0`` (mixed into ``ConstrainedRobot``)."""

    robot: FlexibleJointRobot
    kappa: int
    independent: np.ndarray
    dependent: np.ndarray
    backend: str
    _native: Any

    @property
    def n_free(self) -> int:
        """Degrees of freedom left by the constraints, ``n - kappa``."""
        return self.robot.n - self.kappa

    def full(self, q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
        """Assemble ``q`` (n,) from ``q^1`` (n - kappa,) and ``q^2`` (kappa,)."""
        q = np.empty(self.robot.n)
        q[self.independent] = q1
        q[self.dependent] = q2
        return q

    def _kinematics_tuple(
        self, q: np.ndarray, v: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        raise NotImplementedError  # pragma: no cover - ConstrainedRobot's

    def _dependent_inverse(self, J: np.ndarray, q: np.ndarray) -> np.ndarray:
        raise NotImplementedError  # pragma: no cover - ConstrainedRobot's

    def sigma(
        self,
        q1: np.ndarray,
        guess: np.ndarray | None = None,
        *,
        tol: float = 1e-12,
        max_iter: int = 50,
    ) -> np.ndarray:
        """``q^2 = sigma(q^1)`` by Newton's method on ``Psi(q^1, q^2) = 0``, eq. (10).

        Parameters
        ----------
        q1
            Independent coordinates (n - kappa,).
        guess
            Start for ``q^2`` (kappa,) (default: the neutral configuration's).
        tol
            Stop when ``|Psi|_inf < tol``.

        Raises
        ------
        UnreachableConstraintError
            Newton did not converge (the constraint is out of reach for this q^1),
            including when it keeps running into a pose where ``dPsi/dq^2`` is
            singular (the arm's maximum reach); it steps off an isolated singular
            pose (such as a guess with the elbow straight) by itself.
        """
        q1 = np.asarray(q1, dtype=float)
        if q1.shape != (self.n_free,):
            raise ConstraintError(f"q1 must have shape ({self.n_free},), got {q1.shape}")
        if not np.all(np.isfinite(q1)):
            raise ConstraintError(f"q1 must be finite, got {q1.tolist()} (NaN or inf)")
        q2 = (
            self.robot.neutral()[self.dependent]
            if guess is None
            else np.array(guess, dtype=float).reshape(-1)
        )
        if q2.shape != (self.kappa,) or not np.all(np.isfinite(q2)):
            raise ConstraintError(
                f"guess for q2 must be {self.kappa} finite numbers (the dependent joints "
                f"{[self.robot.joint_names[i] for i in self.dependent]}), got {guess!r}"
            )
        if self.kappa == 0:
            return q2
        kernel = self._kernel()
        if kernel is not None:  # the same Newton steps in C++ (flexjoint.native)
            status, q2n, res, nudges = kernel.sigma(q1, q2, tol, max_iter)
            if status == 0:
                return q2n
        else:
            q2, res, nudges = self._sigma_python(q1, q2, tol, max_iter)
            if res < tol:
                return q2
        raise UnreachableConstraintError(
            f"Newton's method could not reach the constraint from q1={np.round(q1, 6).tolist()} "
            f"(|Psi| = {res:.3g} after {max_iter} iterations, {nudges} nudges off a singular "
            "pose); the surface is out of the arm's reach there: move it closer, choose "
            "another q1, or give a better guess"
        )

    def sigma_path(
        self, Q1: np.ndarray, guess: np.ndarray, *, tol: float = 1e-12, max_iter: int = 50
    ) -> np.ndarray:
        """:meth:`sigma` along the rows of ``Q1`` (N, n - kappa): ``Q2`` (N, kappa).

        Each row warm-starts the next, the first from ``guess`` (kappa,).

        Raises
        ------
        UnreachableConstraintError
            As :meth:`sigma`, for the first row that fails.
        """
        Q1 = np.ascontiguousarray(Q1, dtype=float)
        if Q1.ndim == 1 and self.n_free == 1:
            Q1 = Q1[:, None]
        if Q1.ndim != 2 or Q1.shape[1] != self.n_free:
            raise ConstraintError(
                f"Q1 must have shape (N, {self.n_free}) (one row of independent joints per "
                f"sample), got {Q1.shape}"
            )
        if not np.all(np.isfinite(Q1)):
            rows = np.flatnonzero(~np.all(np.isfinite(Q1), axis=1))
            raise ConstraintError(f"Q1 must be finite; rows {rows[:5].tolist()} hold NaN or inf")
        q2 = np.array(guess, dtype=float).reshape(-1)
        kernel = self._kernel()
        if kernel is None or q2.shape != (self.kappa,) or not np.all(np.isfinite(q2)):
            out = np.empty((Q1.shape[0], self.kappa))
            for i, q1 in enumerate(Q1):
                out[i] = q2 = self.sigma(q1, q2, tol=tol, max_iter=max_iter)
            return out
        status, Q2, row, res, nudges = kernel.sigma_path(Q1, q2, tol, max_iter)
        if status != 0:
            self.sigma(Q1[row], Q2[row - 1] if row else q2, tol=tol, max_iter=max_iter)
            raise AssertionError("sigma_path failed where sigma succeeds")  # pragma: no cover
        return Q2

    def _kernel(self) -> Any:
        """The compiled kinematics of :mod:`flexjoint.native` (built once), or None."""
        if self._native is None:
            from . import native

            system = cast("ConstrainedRobot", self)
            ok = native.unsupported_reason(system) is None and self.backend != "python"
            self._native = native.native_system(system) if ok else False
        return self._native or None

    def _sigma_python(
        self, q1: np.ndarray, q2: np.ndarray, tol: float, max_iter: int
    ) -> tuple[np.ndarray, float, int]:
        """:meth:`sigma`'s Newton iteration in Python: ``(q2, |Psi|_inf, nudges)``."""
        res = np.inf
        nudges = 0
        for _ in range(max_iter):
            q = self.full(q1, q2)
            psi, J, _ = self._kinematics_tuple(q)
            res = float(np.max(np.abs(psi)))
            if res < tol:
                return q2, res, nudges
            try:
                A2_inv = self._dependent_inverse(J, q)  # same singularity test, no SVD
            except SingularConstraintError:
                # Newton cannot step from a singular pose (e.g. IRIS's neutral, elbow
                # straight): nudge q^2 off it; if it keeps coming back, the surface is
                # out of reach (max reach is where dPsi/dq^2 vanishes)
                nudges += 1
                if nudges > 5:
                    break
                q2 = q2 + 1e-2
                continue
            step = A2_inv @ psi
            # damp steps that would throw the joint around
            size = float(np.max(np.abs(step)))
            q2 = q2 - (step if size < 0.5 else step * (0.5 / size))
            if not np.all(np.isfinite(q2)):
                break
        return q2, res, nudges

    def project(self, q: np.ndarray, *, tol: float = 1e-12, max_iter: int = 50) -> np.ndarray:
        """The configuration on the constraint with the same ``q^1`` as ``q`` (n,).

        ``q^2`` starts from ``q``'s own; ``tol`` and ``max_iter`` go to :meth:`sigma`.
        """
        q = self.robot.check_q(q)
        q2 = self.sigma(q[self.independent], q[self.dependent], tol=tol, max_iter=max_iter)
        return self.full(q[self.independent], q2)


__all__ = ["SigmaSolver"]
