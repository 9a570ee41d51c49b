"""A joint reference on the constraint from a tool path on the surface (issue 12, item 1).

:func:`task_space_reference` samples the path at ``rate`` [Hz], solves the
inverse kinematics of the constraint's frame at every sample
(:mod:`flexjoint.taskspace.ik`: pink's QP with a posture task towards
``q_start``, polished by Newton to 1e-12), and smooths the independent joints'
samples ``q^1`` to a C^4 :class:`~flexjoint.controllers.trajectories.Spline` (9th order,
derivatives 1..4 zero at both ends: assumption A2 holds also where the motion
starts and stops). ``q_d^2 = sigma(q_d^1)`` as for any
:class:`~flexjoint.controllers.reference.ConstrainedReference`. Between the
samples the tool leaves the path by the spline's interpolation error
(``docs/taskspace.md`` gives the measured sizes).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.controllers.errors import TrajectoryError
from flexjoint.controllers.reference import ConstrainedReference
from flexjoint.controllers.trajectories import Spline
from flexjoint.exceptions import ConstraintError
from flexjoint.system.constrained_robot import ConstrainedRobot
from flexjoint.system.errors import UnreachableConstraintError
from flexjoint.system.shapes import Plane
from flexjoint.taskspace.errors import IKFailure
from flexjoint.taskspace.force import ForceProfile
from flexjoint.taskspace.ik import FrameIK, IKOptions, solve_samples
from flexjoint.taskspace.paths import Path

Orientation = str | np.ndarray | Callable[[float], Any]


class TaskSpaceReference(ConstrainedReference):
    """A :class:`ConstrainedReference` computed from a tool path by inverse kinematics.

    Made by :func:`task_space_reference`. Besides the reference it keeps:

    Attributes
    ----------
    path
        The tool path (:class:`~flexjoint.taskspace.paths.Path`), world frame [m].
    frame
        Name of the frame that follows the path (the constraint's frame).
    force_profile
        The :class:`~flexjoint.taskspace.ForceProfile` of ``lambda_d``.
    times
        (N,) sample times of the IK [s].
    q_samples
        (N, n) IK configurations at ``times`` [rad] (the spline interpolates their q^1).
    """

    path: Path
    frame: str
    force_profile: ForceProfile
    times: np.ndarray
    q_samples: np.ndarray

    def tool_positions(self, times: Any) -> np.ndarray:
        """World position (N, 3) [m] of :attr:`frame` along the reference at ``times`` (N,) [s].

        Forward kinematics of ``q_d = [q_d^1; sigma(q_d^1)]`` (``times`` in order, sigma
        warm-started from the start): compare with ``path.positions(times)`` for the
        reference's own tool-path error.
        """
        robot = self.system.robot
        data = robot.model.createData()
        fid = robot.frame_id(self.frame)
        out = []
        guess = self._q2_guess.copy()  # from the start's warm start; then leave it as it was
        self.reset()
        for q in self.full_configurations(np.asarray(times, dtype=float)):
            pin.framesForwardKinematics(robot.model, data, q)
            out.append(np.array(data.oMf[fid].translation))
        self._q2_guess = guess
        return np.array(out).reshape(-1, 3)


def _rotation(R: Any, what: str) -> np.ndarray:
    try:
        arr = np.asarray(R, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{what} must be a (3, 3) rotation matrix, got {R!r}") from None
    if (
        arr.shape != (3, 3)
        or not np.all(np.isfinite(arr))
        or not np.allclose(arr @ arr.T, np.eye(3), atol=1e-9)
        or not np.linalg.det(arr) > 0
    ):
        raise TrajectoryError(
            f"{what} must be a (3, 3) rotation matrix (orthonormal, det +1), got {R!r}"
        )
    return arr


def _orientations(
    orientation: Orientation, times: np.ndarray, R0: np.ndarray
) -> Callable[[int], np.ndarray | None]:
    """The target rotation of each sample: i -> (3, 3), or None when free."""
    if isinstance(orientation, str):
        if orientation == "free":
            return lambda i: None
        if orientation == "hold":
            return lambda i: R0
        raise TrajectoryError(
            f"orientation must be 'hold', 'free', a (3, 3) rotation or a callable t -> R, "
            f"got {orientation!r}"
        )
    if callable(orientation):
        rotations = [
            _rotation(orientation(float(t)), f"orientation({float(t):.6g})") for t in times
        ]
        return lambda i: rotations[i]
    R = _rotation(orientation, "orientation")
    return lambda i: R


def _surface_rows(system: ConstrainedRobot, frame_id: int) -> list[Any]:
    """The constraints on ``frame_id``; a constraint on another frame is refused."""
    on_frame = []
    for c, fid in zip(system.constraints, system.frame_ids, strict=True):
        if fid != frame_id:
            name = system.robot.model.frames[frame_id].name
            raise ConstraintError(
                f"task_space_reference moves one frame ({name!r}); the constraint {c!r} is on "
                "another frame: build the reference of such a system with ConstrainedReference"
            )
        on_frame.append(c)
    return on_frame


def _check_pressing(profile: ForceProfile, surfaces: list[Any], times: np.ndarray) -> None:
    """On a table (every constraint a :class:`~flexjoint.system.Plane`) lambda_d >= 0.

    A plane's multiplier is the normal force [N] the surface exerts: a table pushes
    (the tool presses on it), it cannot pull. The profile is checked at the samples.
    """
    if not surfaces or not all(isinstance(c, Plane) for c in surfaces):
        return
    for t in times:
        lam = np.asarray(profile(float(t)), dtype=float)
        if np.any(lam < 0):
            raise TrajectoryError(
                f"force {np.round(lam, 9).tolist()} at t = {float(t):.4f} s is negative: a table "
                "(Plane) pushes the tool, it cannot pull; give a force >= 0 [N] (the tool presses)"
            )


def task_space_reference(
    system: ConstrainedRobot,
    path: Path,
    force: Any = 10.0,
    *,
    frame: str | None = None,
    orientation: Orientation = "hold",
    q_start: np.ndarray | None = None,
    rate: float = 200.0,
    tol: float = 1e-9,
    singular_tol: float = 1e-3,
    posture_cost: float = 1e-3,
) -> TaskSpaceReference:
    """The joint reference that moves ``frame`` along ``path`` on the surface, pressing ``force``.

    Parameters
    ----------
    system
        The constrained robot (the controller's model; only kinematics are used).
    path
        A :class:`~flexjoint.taskspace.LinePath`, :class:`~flexjoint.taskspace.CirclePath`,
        :class:`~flexjoint.taskspace.WaypointPath` (world frame [m]) on the surface.
    force
        ``lambda_d(t)``: a :class:`~flexjoint.taskspace.ForceProfile`, a number or
        (kappa,) numbers, or a callable ``t [s] -> lambda_d``; units of the
        constraint's multiplier ([N] along the normal for a Plane).
    frame
        The frame on the path; default: the frame of the system's first constraint.
    orientation
        ``"hold"``: the frame's orientation at ``q_start``; a (3, 3) rotation
        (world frame); a callable ``t [s] -> R`` (at rest where the path starts and
        stops, like the path, else the C^4 joint spline, at rest there, leaves
        it near the ends); or ``"free"`` (position only, for arms that cannot
        hold an orientation).
    q_start
        (n,) [rad]: start of the IK and target of its posture task (the
        secondary objective: the configuration nearest ``q_start`` in the null
        space of the frame task). Default: the robot's neutral configuration.
    rate
        IK samples per second [Hz] (at least 10 samples).
    tol
        Largest ``|Phi|`` [constraint's units] of a path point, and of the tool
        position error [m] of an IK sample.
    singular_tol
        Smallest allowed singular value of the task Jacobian at a sample.
    posture_cost
        Weight of the posture task (pink cost [cost/rad]; the frame task's is 1).

    Returns
    -------
    TaskSpaceReference
        A ConstrainedReference (``motion``, ``force``, ``full_configuration``) with
        ``path``, ``frame``, ``times``, ``q_samples`` and ``tool_positions(times)``.

    Raises
    ------
    TrajectoryError
        A path point is off the surface (``|Phi| > tol``) or at a singularity
        (smallest singular value below ``singular_tol``), named with its time and point.
    UnreachableConstraintError
        The IK does not converge at a path point (out of reach or of the joint
        limits), named with its time and point.
    """
    robot = system.robot
    if not isinstance(path, Path):
        raise TrajectoryError(f"path must be a LinePath, CirclePath or WaypointPath, got {path!r}")
    if frame is None:
        if not system.constraints:
            raise TrajectoryError("the system has no constraint: pass frame= (the frame to move)")
        frame_id = system.frame_ids[0]
    else:
        frame_id = robot.frame_id(frame)
    frame_name = str(robot.model.frames[frame_id].name)
    surfaces = _surface_rows(system, frame_id)
    try:
        rate = float(rate)
    except (TypeError, ValueError):
        raise TrajectoryError(f"rate must be a number [Hz], got {rate!r}") from None
    if not (np.isfinite(rate) and rate > 0):
        raise TrajectoryError(f"rate must be finite and > 0 [Hz], got {rate!r}")
    N = max(10, int(np.ceil(path.duration * rate)) + 1)
    times = np.linspace(0.0, path.duration, N)
    targets = path.positions(times)
    for c in surfaces:
        for t, X in zip(times, targets, strict=True):
            phi = np.asarray(c.residual(X))
            if np.max(np.abs(phi)) > tol:
                raise TrajectoryError(
                    f"the path leaves the surface at t = {t:.4f} s: point "
                    f"{np.round(X, 6).tolist()} m has Phi = {np.round(phi, 9).tolist()} "
                    f"(|Phi| > tol = {tol:g}) for {c!r}; put the path on the constraint"
                )
    profile = ForceProfile.of(force)
    _check_pressing(profile, surfaces, times)
    q0 = robot.neutral() if q_start is None else robot.check_q(q_start, "q_start")
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q0)
    R0 = np.array(data.oMf[frame_id].rotation)
    rotation = _orientations(orientation, times, R0)
    options = IKOptions(accept=tol, singular_tol=singular_tol, posture_cost=posture_cost)
    ik = FrameIK(robot.model, frame_id, rotation(0) is not None, q0, options)
    try:
        Q = solve_samples(ik, targets, rotation)
    except IKFailure as fail:
        t, X = times[fail.index], np.round(targets[fail.index], 6).tolist()
        if fail.reason == "singular":
            raise TrajectoryError(
                f"the path meets a singularity at t = {t:.4f} s, point {X} m: the smallest "
                f"singular value of {frame_name!r}'s task Jacobian is {fail.sigma_min:.3g} "
                f"(< singular_tol = {singular_tol:g}); move the path away from it"
                + (" or use orientation='free'" if orientation != "free" else "")
            ) from None
        raise UnreachableConstraintError(
            f"{frame_name!r} cannot reach the path at t = {t:.4f} s, point {X} m (IK error "
            f"{fail.error:.3g} > tol = {tol:g}): out of the arm's reach or joint limits; move "
            "the path, or start the IK nearer it with q_start="
        ) from None
    ref = TaskSpaceReference(
        system, Spline(times, Q[:, system.independent], rest=True), profile, q_guess=Q[0]
    )
    ref.path, ref.frame, ref.force_profile = path, frame_name, profile
    ref.times, ref.q_samples = times, Q
    return ref


__all__ = ["TaskSpaceReference", "task_space_reference"]
