"""``q^2 = sigma(q^1)``: the dependent joints on the constraint, eq. (10), by Newton's method.

Functions that :class:`~flexjoint.system.constrained_robot.ConstrainedRobot` calls with itself (any
:class:`Partitioned` object) and its compiled kinematics (or None): :func:`sigma`
and :func:`project` for one configuration, :func:`sigma_path` along many (each
warm-starting the next). The Newton steps run in the compiled kernel of
:mod:`flexjoint.native` when there is one, else in Python (:func:`sigma_python`,
the reference); both take the same steps.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, TypedDict

import numpy as np

from flexjoint.exceptions import ConstraintError
from flexjoint.native.codes import code
from flexjoint.system.errors import SingularConstraintError, UnreachableConstraintError

if TYPE_CHECKING:
    from flexjoint.model.robot import FlexibleJointRobot


class Newton(TypedDict, total=False):
    """Options of the Newton iteration: stop at ``|Psi|_inf < tol``, after ``max_iter`` steps."""

    tol: float
    max_iter: int


class Partitioned(Protocol):
    """What the Newton steps need of a constrained robot (a ``ConstrainedRobot`` has it)."""

    robot: FlexibleJointRobot
    kappa: int
    independent: np.ndarray
    dependent: np.ndarray

    @property
    def n_free(self) -> int: ...  # noqa: D102

    def full(self, q1: np.ndarray, q2: np.ndarray) -> np.ndarray: ...  # noqa: D102

    def kinematics_tuple(  # noqa: D102
        self, q: np.ndarray, v: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]: ...

    def dependent_inverse(self, J: np.ndarray, q: np.ndarray) -> np.ndarray: ...  # noqa: D102


def sigma(
    system: Partitioned,
    kernel: Any,
    q1: np.ndarray,
    guess: np.ndarray | None = None,
    *,
    tol: float = 1e-12,
    max_iter: int = 50,
) -> np.ndarray:
    """``q^2 = sigma(q^1)`` by Newton's method on ``Psi(q^1, q^2) = 0``, eq. (10).

    Parameters
    ----------
    system
        The constrained robot.
    kernel
        Its compiled kinematics (``_native_kernels.System``), or None for the Python steps.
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
    if q1.shape != (system.n_free,):
        raise ConstraintError(f"q1 must have shape ({system.n_free},), got {q1.shape}")
    if not np.all(np.isfinite(q1)):
        raise ConstraintError(f"q1 must be finite, got {q1.tolist()} (NaN or inf)")
    robot, kappa = system.robot, system.kappa
    q2 = (
        robot.neutral()[system.dependent]
        if guess is None
        else np.array(guess, dtype=float).reshape(-1)
    )
    if q2.shape != (kappa,) or not np.all(np.isfinite(q2)):
        raise ConstraintError(
            f"guess for q2 must be {kappa} finite numbers (the dependent joints "
            f"{[robot.joint_names[i] for i in system.dependent]}), got {guess!r}"
        )
    if kappa == 0:
        return q2
    if kernel is not None:  # the same Newton steps in C++ (flexjoint.native)
        status, q2n, res, nudges = kernel.sigma(q1, q2, tol, max_iter)
        if status == code("Status", "OK"):
            return np.asarray(q2n)
    else:
        q2, res, nudges = sigma_python(system, q1, q2, tol, max_iter)
        if res < tol:
            return q2
    raise UnreachableConstraintError(
        f"Newton's method could not reach the constraint from q1={np.round(q1, 6).tolist()} "
        f"(|Psi| = {res:.3g} after {max_iter} iterations, {nudges} nudges off a singular "
        "pose); the surface is out of the arm's reach there: move it closer, choose "
        "another q1, or give a better guess"
    )


def sigma_path(
    system: Partitioned,
    kernel: Any,
    Q1: np.ndarray,
    guess: np.ndarray,
    *,
    tol: float = 1e-12,
    max_iter: int = 50,
) -> np.ndarray:
    """:func:`sigma` (10) along the rows of ``Q1`` (N, n - kappa): ``Q2`` (N, kappa).

    Each row warm-starts the next, the first from ``guess`` (kappa,).

    Raises
    ------
    UnreachableConstraintError
        As :func:`sigma`, for the first row that fails.
    """
    kappa, n_free = system.kappa, system.n_free
    Q1 = np.ascontiguousarray(Q1, dtype=float)
    if Q1.ndim == 1 and n_free == 1:
        Q1 = Q1[:, None]
    if Q1.ndim != 2 or Q1.shape[1] != n_free:
        raise ConstraintError(
            f"Q1 must have shape (N, {n_free}) (one row of independent joints per "
            f"sample), got {Q1.shape}"
        )
    if not np.all(np.isfinite(Q1)):
        rows = np.flatnonzero(~np.all(np.isfinite(Q1), axis=1))
        raise ConstraintError(f"Q1 must be finite; rows {rows[:5].tolist()} hold NaN or inf")
    q2 = np.array(guess, dtype=float).reshape(-1)
    if kernel is None or q2.shape != (kappa,) or not np.all(np.isfinite(q2)):
        out = np.empty((Q1.shape[0], kappa))
        for i, q1 in enumerate(Q1):
            out[i] = q2 = sigma(system, kernel, q1, q2, tol=tol, max_iter=max_iter)
        return out
    status, Q2, row, res, nudges = kernel.sigma_path(Q1, q2, tol, max_iter)
    if status != code("Status", "OK"):
        sigma(system, kernel, Q1[row], Q2[row - 1] if row else q2, tol=tol, max_iter=max_iter)
        raise AssertionError("sigma_path failed where sigma succeeds")  # pragma: no cover
    return np.asarray(Q2)


def sigma_python(
    system: Partitioned, q1: np.ndarray, q2: np.ndarray, tol: float, max_iter: int
) -> tuple[np.ndarray, float, int]:
    """:func:`sigma`'s Newton iteration (10) in Python: ``(q2, |Psi|_inf, nudges)``."""
    res = np.inf
    nudges = 0
    for _ in range(max_iter):
        q = system.full(q1, q2)
        psi, J, _ = system.kinematics_tuple(q)
        res = float(np.max(np.abs(psi)))
        if res < tol:
            return q2, res, nudges
        try:
            A2_inv = system.dependent_inverse(J, q)  # same singularity test, no SVD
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


def project(
    system: Partitioned,
    kernel: Any,
    q: np.ndarray,
    *,
    tol: float = 1e-12,
    max_iter: int = 50,
) -> np.ndarray:
    """The configuration on the constraint with the same ``q^1`` as ``q`` (n,), by (10).

    ``q^2`` starts from ``q``'s own; ``tol`` and ``max_iter`` go to :func:`sigma`.
    """
    q = system.robot.check_q(q)
    ind, dep = system.independent, system.dependent
    q2 = sigma(system, kernel, q[ind], q[dep], tol=tol, max_iter=max_iter)
    return system.full(q[ind], q2)


__all__ = ["Newton", "Partitioned", "project", "sigma", "sigma_path", "sigma_python"]
