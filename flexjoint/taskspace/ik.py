"""Inverse kinematics of one frame along sampled targets: pink, then Newton with a posture step.

1. **pink** (``pin-pink``, a maintained differential-IK library on Pinocchio)
   brings ``q_start`` to the first target: a :class:`pink.tasks.FrameTask` on
   the frame (position, and orientation unless it is free) and a
   :class:`pink.tasks.PostureTask` towards ``q_start`` with the small weight
   ``posture_cost``, inside the model's joint limits, solved as QPs (``daqp``)
   until the frame is within ``coarse_tol`` of the target. That is the large
   move, where joint limits and the QP's damping matter.
2. **Newton** with Pinocchio's frame Jacobian, at every sample from the
   previous one: ``dq = J^+ e + (I - J^+ J)(q_start - q)`` until the task error
   and the null-space step are below ``tol`` and ``null_tol``. The fixed point
   is the documented secondary objective: of the configurations that place
   the frame, the one (locally) nearest ``q_start`` (it acts only on a
   redundant arm, e.g. Panda's elbow). pink is not used here: its weighted QP
   stops where the posture cost balances a small frame error (1e-8 .. 1e-6 m,
   the reference needs 1e-12) and took ~23 QPs per sample to get within 1e-6
   (6.8 s for Panda's 4 s circle at 200 Hz, against 1.8 s now).

The task directions are those the arm can move near ``q_start``: the left
singular vectors of the task Jacobians at ``q_start`` and two configurations
0.05 rad from it, side by side, with a singular value above 1e-9 (a
planar arm has 2 position directions and 1 rotation; a 6-joint arm all 6).
The smallest singular value of the task Jacobian in those directions is the
singularity measure checked at every sample.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from flexjoint.taskspace.errors import IKFailure

#: Singular values of the start's task Jacobian at or below this are directions the arm
#: cannot move in at all (a planar arm's out-of-plane rows).
STRUCTURAL_TOL = 1e-9


@dataclass(frozen=True)
class IKOptions:
    """Settings of :func:`solve_samples`.

    Attributes
    ----------
    tol
        Largest task error after polishing, max norm [m or rad].
    accept
        A sample whose task error stays above this is refused [m or rad].
    null_tol
        Largest null-space step towards ``q_start`` at the solution [rad].
    coarse_tol
        pink steps stop below this task error [m or rad].
    posture_cost
        Weight of the posture task relative to the frame task (pink's costs:
        frame 1 [cost/m], [cost/rad]; posture this [cost/rad]).
    singular_tol
        Smallest allowed singular value of the task Jacobian [m/rad or 1].
    pink_steps, newton_steps
        Iteration caps per sample.
    """

    tol: float = 1e-12
    accept: float = 1e-9
    null_tol: float = 1e-11
    coarse_tol: float = 1e-4
    posture_cost: float = 1e-3
    singular_tol: float = 1e-3
    pink_steps: int = 100
    newton_steps: int = 60


class FrameIK:
    """IK of a frame on a robot's ``pin.Model`` (position, optionally orientation).

    Parameters
    ----------
    model
        The robot's model (nq == nv: revolute or prismatic joints).
    frame_id
        Index of the frame in ``model.frames``.
    orient
        False: position only ("free" orientation).
    q_start
        (n,) [rad] start of the first sample and posture target.
    options
        :class:`IKOptions`.
    """

    def __init__(
        self,
        model: pin.Model,
        frame_id: int,
        orient: bool,
        q_start: np.ndarray,
        options: IKOptions,
    ) -> None:
        import pink
        from pink.limits import ConfigurationLimit
        from pink.tasks import FrameTask, PostureTask

        self._pink = pink
        self._limits = [ConfigurationLimit(model)]  # joint position limits (geometric IK)
        self.model = model
        self.data = model.createData()
        self.fid = int(frame_id)
        frame = str(model.frames[self.fid].name)
        self.orient = orient
        self.options = options
        self.q_start = np.array(q_start, dtype=float)
        self.frame_task = FrameTask(
            frame, position_cost=1.0, orientation_cost=1.0 if orient else 0.0
        )
        self.posture = PostureTask(cost=options.posture_cost)
        self.posture.set_target(self.q_start)
        rows = 6 if orient else 3
        # at q_start and two nearby configurations: a singular q_start loses no direction
        nudge = 0.05 * np.sin(np.arange(1, model.nv + 1))
        J = np.hstack([self._jacobian(self.q_start + k * nudge)[:rows] for k in (0.0, 1.0, -1.0)])
        U, S, _ = np.linalg.svd(J)
        self.directions = U[:, : int(np.sum(S > STRUCTURAL_TOL * np.sqrt(3)))]  # (rows, d)

    def _jacobian(self, q: np.ndarray) -> np.ndarray:
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameJacobian(self.model, self.data, self.fid, pin.LOCAL_WORLD_ALIGNED)

    def error(self, q: np.ndarray, p: np.ndarray, R: np.ndarray | None) -> np.ndarray:
        """Task error (3,) or (6,): target minus frame position [m], then log3(R R_q^T) [rad]."""
        pin.framesForwardKinematics(self.model, self.data, q)
        M = self.data.oMf[self.fid]
        e = p - M.translation
        if not self.orient:
            return e
        assert R is not None
        return np.concatenate([e, pin.log3(R @ M.rotation.T)])

    def sigma_min(self, q: np.ndarray) -> float:
        """Smallest singular value of the task Jacobian in the task directions at ``q``."""
        rows = 6 if self.orient else 3
        J = self.directions.T @ self._jacobian(q)[:rows]
        return float(np.linalg.svd(J, compute_uv=False)[-1]) if J.size else 0.0

    def coarse(self, q: np.ndarray, p: np.ndarray, R: np.ndarray | None) -> np.ndarray:
        """Steps of pink's QP from ``q`` towards ``p`` (3,) [m] (and ``R``), in the joint limits."""
        o = self.options
        config = self._pink.Configuration(self.model, self.data, q.copy())
        self.frame_task.set_target(pin.SE3(np.eye(3) if R is None else R, p))
        for _ in range(o.pink_steps):
            if np.max(np.abs(self.error(config.q, p, R))) < o.coarse_tol:
                break
            v = self._pink.solve_ik(
                config,
                [self.frame_task, self.posture],
                1.0,
                solver="daqp",
                limits=self._limits,
                safety_break=False,
            )
            config.update(config.integrate(v, 1.0))
        return np.array(config.q)

    def solve(self, q: np.ndarray, p: np.ndarray, R: np.ndarray | None) -> tuple[np.ndarray, float]:
        """``q`` (n,) placing the frame at ``p`` (3,) [m] (and ``R`` (3, 3)), and its error.

        Newton steps from ``q``: the minimal-norm step on the task error plus the
        null-space step towards ``q_start``, ``dq = J^+ e + (I - J^+ J)(q_start - q)``,
        until both are below ``options.tol``: the fixed point is the configuration
        nearest ``q_start`` (locally) that places the frame.
        """
        o = self.options
        rows = 6 if self.orient else 3
        err = np.inf
        for _ in range(o.newton_steps):
            e = self.error(q, p, R)
            err = float(np.max(np.abs(e)))
            J = self.directions.T @ self._jacobian(q)[:rows]
            Jp = np.linalg.pinv(J)
            drift = self.q_start - q
            null = drift - Jp @ (J @ drift)
            if err < o.tol and np.max(np.abs(null)) < o.null_tol:
                break
            q = q + Jp @ (self.directions.T @ e) + null
        return q, err


def solve_samples(
    ik: FrameIK,
    targets: np.ndarray,
    rotation: Callable[[int], np.ndarray | None],
) -> np.ndarray:
    """Joint samples (N, n) [rad] placing the frame at ``targets`` (N, 3) [m], each warm-started.

    ``rotation(i)`` is the target orientation (3, 3) of sample i (None: free).
    Raises :class:`~flexjoint.taskspace.errors.IKFailure` at the first sample that does
    not converge to ``options.accept`` ("unreachable") or converges where the task
    Jacobian's smallest singular value is below ``options.singular_tol`` ("singular").
    """
    q = ik.q_start.copy()
    out = np.empty((len(targets), ik.model.nq))
    o = ik.options
    for i, p in enumerate(targets):
        if i == 0:
            q = ik.coarse(q, p, rotation(0))
        q, err = ik.solve(q, p, rotation(i))
        smin = ik.sigma_min(q)
        if not err < o.accept:
            raise IKFailure(i, "unreachable", err, smin, q)
        if smin < o.singular_tol:
            raise IKFailure(i, "singular", err, smin, q)
        out[i] = q
    return out


__all__ = ["IKOptions", "FrameIK", "STRUCTURAL_TOL", "solve_samples"]
