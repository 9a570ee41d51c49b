"""Metrics of a run on a surface in task space: the tool-path error and the relative force error."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.loop.errors import RunLogError
from flexjoint.loop.runlog import RunLog
from flexjoint.model.robot import FlexibleJointRobot
from flexjoint.system.constrained_robot import ConstrainedRobot

#: Default settling time [s]: errors are measured from this time of the run on.
SETTLE = 0.5


def _window(log: RunLog, settle: float) -> np.ndarray:
    """Rows of ``log`` at ``t >= settle`` [s] (a :class:`RunLogError` if there are none)."""
    if not isinstance(log, RunLog):
        raise RunLogError(f"log must be a RunLog (RunLog.load(path)), got {type(log).__name__}")
    try:
        settle = float(settle)
    except (TypeError, ValueError):
        raise RunLogError(f"settle must be a time [s], got {settle!r}") from None
    if not np.isfinite(settle) or settle < 0:
        raise RunLogError(f"settle must be a finite time >= 0 [s], got {settle!r}")
    stopped = stopped_at(log)
    if stopped is not None:
        raise RunLogError(stopped)
    rows = np.flatnonzero(log.t >= settle - 1e-12)
    if rows.size == 0:
        end = float(log.t[-1]) if len(log) else 0.0
        raise RunLogError(
            f"the run ends at t = {end:.3f} s, before settle = {settle} s: run longer or "
            "pass a smaller settle"
        )
    return rows


def stopped_at(log: RunLog) -> str | None:
    """Why a run stopped early, with the time (None for a completed run).

    ``"the run diverged at t = 1.234 s (q: ...); its errors after settling do not exist:
    ..."``, or the same for a run interrupted or failed.
    """
    if log.status == "completed":
        return None
    meta = log.metadata
    t = meta.get("diverged_at", meta.get("stopped_at", log.t[-1] if len(log) else 0.0))
    what = {"diverged": "diverged", "interrupted": "was interrupted"}.get(log.status, "failed")
    why = " ".join(str(meta.get("message", "")).split())
    return (
        f"the run {what} at t = {float(t):.4g} s ({why}); errors after settling are not "
        "defined for it: fix the run (gains, period, start) before measuring it"
    )


def tool_path_points(
    log: RunLog, robot: FlexibleJointRobot | ConstrainedRobot, frame: str | int
) -> np.ndarray:
    """World positions (N, 3) [m] of ``frame`` at the logged link angles ``log.q`` (N, n)."""
    robot = robot.robot if isinstance(robot, ConstrainedRobot) else robot
    if not isinstance(robot, FlexibleJointRobot):
        raise RunLogError(
            f"robot must be a FlexibleJointRobot or ConstrainedRobot, got {type(robot).__name__}"
        )
    if log.q.ndim != 2 or log.q.shape[1] != robot.n:
        raise RunLogError(
            f"the run log's q has shape {log.q.shape}, robot {robot.name!r} has n = {robot.n}: "
            "use the robot the run was made with"
        )
    fid = robot.frame_id(frame)
    model, data = robot.model, robot.model.createData()
    out = np.full((len(log), 3), np.nan)
    for k, q in enumerate(log.q):
        if np.all(np.isfinite(q)):
            pin.framesForwardKinematics(model, data, q)
            out[k] = data.oMf[fid].translation
    return out


def tool_path_error(
    log: RunLog,
    system: ConstrainedRobot | FlexibleJointRobot,
    path: Any,
    frame: str | int | None = None,
    settle: float = SETTLE,
) -> float:
    """Largest distance [m] between the tool point and the path after settling.

    The tool point is ``frame``'s position by forward kinematics of the logged
    link angles ``q`` (not the controller's estimate); the path's point is
    ``path.position(t)`` at the same times (world frame).

    Parameters
    ----------
    log
        The run.
    system
        The system (or robot) the run was made with: its kinematics give the
        tool point. Use the plant's (the true kinematics).
    path
        A task-space path (``position(t) -> (3,)`` [m]), or a task-space
        reference with ``.path`` and ``.frame`` (then ``frame`` defaults to its frame).
    frame
        The tool frame; default the reference's frame, else the frame of the
        system's first constraint.
    settle
        Time [s] from which the error is measured.

    Returns
    -------
    float
        ``max_t ||p_tool(t) - path.position(t)||`` over ``t >= settle`` [m]; NaN
        if a logged state is not finite in that window.

    Raises
    ------
    RunLogError
        The run diverged or stopped early (the message says so, and when), ends
        before ``settle``, or does not fit the robot; a frame error if ``frame`` is
        missing and cannot be found.
    """
    if frame is None:
        frame = getattr(path, "frame", None)
    if hasattr(path, "path") and not hasattr(path, "position"):
        path = path.path
    if not callable(getattr(path, "position", None)):
        raise RunLogError(
            f"path must have position(t) (a LinePath, CirclePath, WaypointPath or a task-space "
            f"reference), got {type(path).__name__}"
        )
    if frame is None:
        if not isinstance(system, ConstrainedRobot) or not system.constraints:
            raise RunLogError("give frame= (the tool frame): the system has no constraint")
        frame = system.constraints[0].frame
    rows = _window(log, settle)
    sub = RunLog({k: v[rows] for k, v in log.signals.items()}, {}, dict(log.metadata))
    tool = tool_path_points(sub, system, frame)
    times = sub.t
    if callable(getattr(path, "positions", None)):
        goal = np.asarray(path.positions(times), dtype=float)
    else:
        goal = np.array([path.position(float(t)) for t in times], dtype=float)
    if np.any(~np.isfinite(tool)):
        return float("nan")
    return float(np.max(np.linalg.norm(tool - goal, axis=1)))


def relative_force_error(log: RunLog, settle: float = SETTLE) -> float:
    """``max |lambda - lambda_d| / max |lambda_d|`` over ``t >= settle`` [s] (a fraction).

    Raises
    ------
    RunLogError
        The run ends before ``settle``, has no constraint force, or ``lambda_d`` is 0.
    """
    rows = _window(log, settle)
    if log.lam.ndim != 2 or log.lam.shape[1] == 0:
        raise RunLogError("the run has no constraint force (kappa = 0)")
    scale = float(np.max(np.abs(log.lam_des[rows])))
    if scale == 0.0:
        raise RunLogError("lambda_d is 0 after settle: a relative force error is undefined")
    return float(np.max(np.abs(log.lam[rows] - log.lam_des[rows]))) / scale


__all__ = ["SETTLE", "relative_force_error", "stopped_at", "tool_path_error", "tool_path_points"]
