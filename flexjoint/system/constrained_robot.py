"""A robot under end-effector constraints: J_c, partition, sigma, L, L' and eqs. (9)-(15).

``Psi(q) = Phi(H(q))`` stacks every constraint (kappa rows). ``J_c = dPhi/dX dH/dq`` uses
Pinocchio frame Jacobians (LOCAL_WORLD_ALIGNED, linear rows), and ``J_c'`` Pinocchio's Jacobian
time variation plus the constraint Hessian: ``J_c' = (H X')^T J + dPhi/dX J'``.

The partition ``q = (q^1, q^2)`` puts the ``n - kappa`` independent joints in ``q^1``; then
``L = [I; -(dPsi/dq^2)^-1 dPsi/dq^1]`` (rows in joint order), ``L' = [0; -(dPsi/dq^2)^-1 J_c' L]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Unpack

import numpy as np
import pinocchio as pin
import scipy.linalg

from flexjoint import native
from flexjoint.exceptions import ConstraintError
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.model.validation import check_constraint_frames, joint_arrays
from flexjoint.system import sigma as newton
from flexjoint.system.constraints import Constraint
from flexjoint.system.errors import OffConstraintError, SingularConstraintError
from flexjoint.system.sigma import Newton

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class ConstraintKinematics:
    """Constraint quantities at one state (q, q').

    Attributes
    ----------
    psi
        ``Psi(q)`` (kappa,).
    J
        ``J_c(q)`` (kappa, n).
    Jdot
        ``J_c'(q, q')`` (kappa, n); None when only positions were evaluated.
    """

    psi: np.ndarray
    J: np.ndarray
    Jdot: np.ndarray | None


class ConstrainedRobot:
    """A :class:`FlexibleJointRobot` whose end effector obeys ``Phi(X) = 0``.

    Parameters
    ----------
    robot
        The robot (link model + drives).
    constraints
        One or more constraints; their rows stack to kappa.
    independent
        Joint names or indices of ``q^1`` (n - kappa of them). ``None`` picks
        them automatically at ``q_ref`` (pivoted QR of J_c: the kappa columns
        that make ``dPsi/dq^2`` best conditioned become ``q^2``).
    q_ref
        Configuration used for the automatic partition (default neutral); the
        constraint Jacobian must have full rank there.
    singular_tol
        Smallest allowed ``sigma_min(dPsi/dq^2) / max(1, sigma_max(J_c))``.
    backend
        ``"auto"``: :meth:`sigma` runs its Newton steps in the compiled kernel of
        :mod:`flexjoint.native` when that covers the robot and constraints;
        ``"python"``: always in Python.

    Raises
    ------
    SingularConstraintError
        The automatic partition was asked for at a ``q_ref`` where ``J_c`` has
        lost rank (e.g. IRIS's neutral pose, elbow straight, on a circle).
    """

    def __init__(
        self,
        robot: FlexibleJointRobot,
        constraints: Constraint | Sequence[Constraint],
        *,
        independent: Sequence[str | int] | None = None,
        q_ref: np.ndarray | None = None,
        singular_tol: float = 1e-8,
        backend: str = "auto",
    ) -> None:
        if isinstance(constraints, Constraint):
            constraints = [constraints]
        elif not isinstance(constraints, (list, tuple)):
            raise ConstraintError(
                f"constraints must be a Constraint or a list of them, got {constraints!r}"
            )
        constraints = list(constraints)
        for c in constraints:
            if not isinstance(c, Constraint):
                raise ConstraintError(f"not a Constraint: {c!r}")
        self.robot = robot
        self.constraints: tuple[Constraint, ...] = tuple(constraints)
        self.frame_ids = tuple(robot.frame_id(c.frame) for c in constraints)
        check_constraint_frames(robot.model, self.constraints, self.frame_ids)
        self._pairs = tuple(zip(self.constraints, self.frame_ids, strict=True))
        self._hessians = tuple(
            c.hessian(np.zeros(3)) if c.constant_hessian else None for c in self.constraints
        )
        self.kappa = int(sum(c.dim for c in constraints))
        n = robot.n
        if self.kappa >= n:
            raise ConstraintError(
                f"{self.kappa} constraint rows leave no free motion for {n} joints; "
                "remove constraints or use an arm with more joints"
            )
        self.singular_tol = float(singular_tol)
        if backend not in ("auto", "python"):
            raise ConstraintError(f"unknown backend {backend!r}; use 'auto' or 'python'")
        self.backend = backend
        self._native: Any = None
        self._data = robot.model.createData()
        if independent is None and self.kappa == 0:
            independent = list(range(n))  # no constraint: every joint is free
        if independent is None:
            q0 = robot.neutral() if q_ref is None else robot.check_q(q_ref, "q_ref")
            J = self.kinematics(q0).J
            _, _, piv = scipy.linalg.qr(J, pivoting=True)
            dep = np.sort(piv[: self.kappa])
            indep = np.array([i for i in range(n) if i not in set(dep.tolist())])
        else:
            idx = [robot.joint_index(j) if isinstance(j, str) else int(j) for j in independent]
            if (
                len(idx) != n - self.kappa
                or len(set(idx)) != len(idx)
                or any(not 0 <= i < n for i in idx)
            ):
                raise ConstraintError(
                    f"independent joints must be {n - self.kappa} distinct joints of "
                    f"{list(robot.joint_names)}, got {list(independent)}"
                )
            indep = np.array(sorted(idx), dtype=int)
            dep = np.array([i for i in range(n) if i not in set(idx)], dtype=int)
        self.independent: np.ndarray = indep
        self.dependent: np.ndarray = dep
        self._L_template = np.zeros((n, n - self.kappa))
        self._L_template[indep, np.arange(n - self.kappa)] = 1.0
        if independent is None:
            try:
                self._dependent_block(J, q0)
            except SingularConstraintError:
                raise SingularConstraintError(
                    f"cannot choose the independent joints automatically at "
                    f"q_ref={np.round(q0, 6).tolist()}: the constraint Jacobian "
                    f"{np.round(J, 6).tolist()} has lost rank there (the default q_ref is the "
                    "neutral configuration); pass q_ref= a configuration on the constraint "
                    "away from singular poses, or independent=[...]"
                ) from None

    def __getstate__(self) -> dict[str, Any]:
        """Copies and pickles leave the compiled kernel behind (it is rebuilt on use)."""
        return {**self.__dict__, "_native": None}

    # ----------------------------------------------------------- basics
    @property
    def n(self) -> int:
        """Number of joints."""
        return self.robot.n

    @property
    def n_free(self) -> int:
        """Degrees of freedom left by the constraints, ``n - kappa``."""
        return self.robot.n - self.kappa

    def full(self, q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
        """Assemble ``q`` (n,) from ``q^1`` (n - kappa,) and ``q^2`` (kappa,), eq. (9)."""
        q = np.empty(self.robot.n)
        q[self.independent] = q1
        q[self.dependent] = q2
        return q

    def sigma(self, q1: np.ndarray, guess: Any = None, **kw: Unpack[Newton]) -> np.ndarray:
        """``q^2 = sigma(q^1)`` (kappa,), eq. (10): :func:`.sigma.sigma` (``tol``, ``max_iter``)."""
        return newton.sigma(self, self._kernel(), q1, guess, **kw)

    def sigma_path(self, Q1: np.ndarray, guess: Any, **kw: Unpack[Newton]) -> np.ndarray:
        """:meth:`sigma` along the rows of ``Q1`` (N, n - kappa): :func:`.sigma.sigma_path`."""
        return newton.sigma_path(self, self._kernel(), Q1, guess, **kw)

    def project(self, q: np.ndarray, **kw: Unpack[Newton]) -> np.ndarray:
        """``q`` (n,) moved onto the constraint at the same ``q^1``: :func:`.sigma.project`."""
        return newton.project(self, self._kernel(), q, **kw)

    def _kernel(self) -> Any:
        """The compiled kinematics of :mod:`flexjoint.native` (built once), or None."""
        if self._native is None:
            ok = self.backend != "python" and native.unsupported_reason(self) is None
            self._native = native.native_system(self) if ok else False
        return self._native or None

    def __repr__(self) -> str:
        names = [self.robot.joint_names[i] for i in self.independent]
        return (
            f"ConstrainedRobot({self.robot.name!r}, kappa={self.kappa}, independent={names}, "
            f"constraints={[type(c).__name__ for c in self.constraints]})"
        )

    def describe(self) -> list[dict]:
        """JSON-ready description of the constraints."""
        return [c.describe() for c in self.constraints]

    # ------------------------------------------------------- kinematics (6)-(7)
    @joint_arrays(1, "points")
    def points(self, q: np.ndarray) -> np.ndarray:
        """World positions of the constrained points (m, 3) [m]."""
        model, data = self.robot.model, self._data
        pin.forwardKinematics(model, data, q)
        out = np.empty((len(self.frame_ids), 3))
        for i, fid in enumerate(self.frame_ids):
            out[i] = pin.updateFramePlacement(model, data, fid).translation
        return out

    def kinematics(self, q: np.ndarray, v: np.ndarray | None = None) -> ConstraintKinematics:
        """``Psi``, ``J_c`` and (if ``v`` is given) ``J_c'`` at ``(q, v)``."""
        return ConstraintKinematics(*self.kinematics_tuple(q, v))

    @joint_arrays(2, "the constraint kinematics")
    def kinematics_tuple(
        self, q: np.ndarray, v: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """``(Psi (kappa,), J_c (kappa, n), J_c' (kappa, n) or None)``, no dataclass."""
        model, data = self.robot.model, self._data
        if v is None:
            pin.computeJointJacobians(model, data, q)
        else:
            pin.computeJointJacobiansTimeVariation(model, data, q, v)
        psi = np.empty(self.kappa)
        J = np.empty((self.kappa, self.n))
        Jdot = None if v is None else np.empty((self.kappa, self.n))
        row = 0
        for (c, fid), H in zip(self._pairs, self._hessians, strict=True):
            X = pin.updateFramePlacement(model, data, fid).translation
            Jp = pin.getFrameJacobian(model, data, fid, LWA)[:3]
            g = c.gradient(X)
            k = c.dim
            psi[row : row + k] = c.residual(X)
            J[row : row + k] = g @ Jp
            if Jdot is not None:
                dJp = pin.getFrameJacobianTimeVariation(model, data, fid, LWA)[:3]
                HXd = (c.hessian(X) if H is None else H) @ (Jp @ v)  # (k, 3)
                Jdot[row : row + k] = HXd @ Jp + g @ dJp
            row += k
        return psi, J, Jdot

    def stabilized_terms(
        self, data: pin.Data, v: np.ndarray, rate: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(J_c (kappa, n), gamma (kappa,))`` with ``gamma = J_c' q' + 2 w Psi' + w^2 Psi``.

        Hot path of the plant: ``data`` must hold ``pin.computeAllTerms(model, data, q, v)``
        (placements, Jacobians, velocities, zero-acceleration drift): no kinematics repeated.
        """
        model = self.robot.model
        if len(self._pairs) == 1:
            c, fid = self._pairs[0]
            X = pin.updateFramePlacement(model, data, fid).translation
            Jp = pin.getFrameJacobian(model, data, fid, LWA)[:3]
            acc = pin.getFrameClassicalAcceleration(model, data, fid, LWA).linear
            return c.stabilized_terms(X, Jp, Jp @ v, acc, rate)
        Js, gammas = [], []
        for c, fid in self._pairs:
            X = pin.updateFramePlacement(model, data, fid).translation
            Jp = pin.getFrameJacobian(model, data, fid, LWA)[:3]
            acc = pin.getFrameClassicalAcceleration(model, data, fid, LWA).linear
            Ji, gi = c.stabilized_terms(X, Jp, Jp @ v, acc, rate)
            Js.append(Ji)
            gammas.append(gi)
        return np.vstack(Js), np.concatenate(gammas)

    # ----------------------------------------------------- partition (9)-(11)
    def _dependent_block(self, J: np.ndarray, q: np.ndarray) -> np.ndarray:
        A2 = J[:, self.dependent]
        if self.kappa == 0:
            return A2
        s = np.linalg.svd(A2, compute_uv=False)
        scale = max(1.0, float(np.linalg.svd(J, compute_uv=False)[0]))
        if s[-1] < self.singular_tol * scale:
            raise SingularConstraintError(
                f"the constraint Jacobian dPsi/dq^2 is singular at q={np.round(q, 6).tolist()} "
                f"(smallest singular value {s[-1]:.3g}); move away from the singular pose "
                "(e.g. a straight elbow on the circle) or choose other independent joints"
            )
        return A2

    def L(self, q: np.ndarray, J: np.ndarray | None = None) -> np.ndarray:
        """``L(q)`` (n, n - kappa) with ``q' = L q^1'``, eq. (11); rows in joint order."""
        if J is None:
            J = self.kinematics(q).J
        if self.kappa == 0:
            return self._L_template.copy()
        A2 = self._dependent_block(J, q)
        L = np.zeros((self.n, self.n_free))
        L[self.independent, np.arange(self.n_free)] = 1.0
        L[self.dependent] = -np.linalg.solve(A2, J[:, self.independent])
        return L

    def L_and_Ldot(
        self, q: np.ndarray, v: np.ndarray, kin: ConstraintKinematics | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``L(q)`` and ``L'(q, q')`` (n, n - kappa) each."""
        if kin is None or kin.Jdot is None:
            _, J, Jdot = self.kinematics_tuple(q, v)
        else:
            J, Jdot = kin.J, kin.Jdot
        assert Jdot is not None
        return self._L_and_Ldot(q, J, Jdot)

    def reduced_kinematics(
        self, q: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(J_c, J_c', L, L')`` at ``(q, q')`` in one kinematics pass (controller hot path)."""
        _, J, Jdot = self.kinematics_tuple(q, v)
        assert Jdot is not None
        L, Ld = self._L_and_Ldot(q, J, Jdot)
        return J, Jdot, L, Ld

    def dependent_inverse(self, J: np.ndarray, q: np.ndarray) -> np.ndarray:
        """``(dPsi/dq^2)^-1`` (kappa, kappa), with :meth:`_dependent_block`'s singularity test.

        The common, well-conditioned case needs no SVD: ``1/||A2^-1||_F`` bounds the smallest
        singular value from below and ``||J||_F`` the largest from above, so the exact test
        runs only when these bounds are inconclusive.
        """
        A2 = J[:, self.dependent]
        tol = self.singular_tol
        if self.kappa == 0:
            return np.zeros((0, 0))
        if self.kappa == 1:
            a = float(A2[0, 0])
            if abs(a) < tol * max(1.0, float(np.sqrt(J[0] @ J[0]))):
                self._dependent_block(J, q)  # raises with the full message
            return np.array([[1.0 / a]])
        try:
            inv = np.linalg.inv(A2)
        except np.linalg.LinAlgError:
            self._dependent_block(J, q)
            raise
        if 1.0 / float(np.linalg.norm(inv)) < tol * max(1.0, float(np.linalg.norm(J))):
            self._dependent_block(J, q)
        return inv

    def _L_and_Ldot(
        self, q: np.ndarray, J: np.ndarray, Jdot: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        inv = self.dependent_inverse(J, q)
        L = self._L_template.copy()
        L[self.dependent] = -inv @ J[:, self.independent]
        Ld = np.zeros_like(L)
        Ld[self.dependent] = -inv @ (Jdot @ L)
        return L, Ld

    def check_on_constraint(
        self, q: np.ndarray, v: np.ndarray | None = None, tol: float = 1e-8
    ) -> None:
        """Raise :class:`OffConstraintError` unless ``|Psi(q)| <= tol`` (and ``|J_c v| <= tol``)."""
        kin = self.kinematics(q)
        err = float(np.max(np.abs(kin.psi), initial=0.0))
        if err > tol:
            raise OffConstraintError(
                f"q={np.round(q, 6).tolist()} is off the constraint (|Psi| = {err:.3g} > {tol:g}); "
                "start on it, e.g. with ConstrainedRobot.project(q)"
            )
        if v is not None:
            verr = float(np.max(np.abs(kin.J @ v), initial=0.0))
            if verr > tol * max(1.0, float(np.max(np.abs(v)))):
                raise OffConstraintError(
                    f"velocity {np.round(v, 6).tolist()} leaves the constraint "
                    f"(|J_c q'| = {verr:.3g}); use q' = L q1'"
                )

    # ---------------------------------------------------- reduced dynamics (12)
    def reduced_terms(
        self, q: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(D L, B, G, L, L')`` of eq. (12) at ``(q, q')``.

        ``B = D L' + C L`` (n, n - kappa); ``D L`` (n, n - kappa); ``G`` (n,).
        """
        robot = self.robot
        L, Ld = self.L_and_Ldot(q, v)
        D = robot.mass_matrix(q)
        C = robot.coriolis_matrix(q, v)
        G = robot.gravity(q)
        return D @ L, D @ Ld + C @ L, G, L, Ld


__all__ = ["ConstrainedRobot", "ConstraintKinematics"]
