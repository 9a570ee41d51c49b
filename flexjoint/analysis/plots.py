"""Figures of runs (matplotlib, Agg): tracking, force, torques, parameter estimates, tool paths.

:func:`plot_response` and :func:`plot_parameters` draw one run;
:func:`plot_runs` draws several side by side (one figure per quantity, a line
or a panel per run). Every figure is written atomically.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from flexjoint.exceptions import FlexJointError
from flexjoint.files import FileWriteError, check_output, write_with
from flexjoint.loop.errors import RunLogError
from flexjoint.loop.runlog import RunLog
from flexjoint.model.robot import FlexibleJointRobot


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _title(log: RunLog) -> str:
    name = log.metadata.get("scenario", log.metadata.get("robot_name", "run"))
    fig = log.metadata.get("figure", "")
    status = ""
    if log.diverged:
        status = f" -- diverged at t = {float(log.metadata.get('diverged_at', log.t[-1])):.3f} s"
    elif log.status in ("interrupted", "failed"):
        end = float(log.t[-1]) if len(log) else 0.0
        status = f" -- {log.status} at t = {float(log.metadata.get('stopped_at', end)):.3f} s"
    return f"{name}{f' ({fig})' if fig else ''}{status}"


def _save(plt: Any, fig: Any, path: str | Path) -> Path:
    """Write the figure atomically (format from the suffix, PNG without one) and close it."""
    path = Path(path)
    try:
        fig.tight_layout()
        fmt = path.suffix[1:].lower() or "png"
        write_with(path, lambda fh: fig.savefig(fh, dpi=110, format=fmt))
    except ValueError as exc:  # matplotlib: unknown format
        raise FileWriteError(f"cannot write figure {str(path)!r}: {exc}", path=path) from None
    finally:
        plt.close(fig)
    return path


def plot_response(log: RunLog, path: str | Path) -> Path:
    """Tracking error, force error, torques and constraint drift in one PNG."""
    plt = _pyplot()
    t = log.t
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    idx = [int(i) for i in log.metadata.get("independent", range(log.q.shape[1]))]
    names = log.metadata.get("joint_names", [f"q{i + 1}" for i in range(log.q.shape[1])])
    for i in idx:
        ax[0, 0].plot(t, np.rad2deg(log.q[:, i] - log.q_des[:, i]), label=f"{names[i]}")
    ax[0, 0].set_ylabel("q - q_d [deg] (independent joints)")
    ax[0, 0].legend(fontsize=7)
    for j in range(log.lam.shape[1]):
        ax[0, 1].plot(t, log.lam[:, j] - log.lam_des[:, j], label=f"lambda{j + 1} - lambda_d")
    ax[0, 1].set_ylabel("force error lambda - lambda_d")
    if log.lam.shape[1]:
        ax[0, 1].legend(fontsize=7)
    for i in range(log.u.shape[1]):
        line = ax[1, 0].plot(t, log.u[:, i], label=f"u {names[i]}")[0]
        ax[1, 0].plot(t, log.tau_s[:, i], "--", color=line.get_color(), lw=0.8)
    ax[1, 0].set_ylabel("u (solid), tau_s (dashed) [N m]")
    ax[1, 0].legend(fontsize=7)
    ax[1, 1].semilogy(
        t, np.maximum(np.abs(log.tau_s - log.tau_sd).max(axis=1), 1e-16), label="|tau_s - tau_sd|"
    )
    if log.psi.shape[1]:
        drift = np.maximum(np.abs(log.psi).max(axis=1), 1e-18)
        ax[1, 1].semilogy(t, drift, label="|Psi| (drift)")
    ax[1, 1].set_ylabel("torque error [N m], drift")
    ax[1, 1].legend(fontsize=7)
    for a in ax[1]:
        a.set_xlabel("t [s]")
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.suptitle(_title(log))
    return _save(plt, fig, path)


def plot_parameters(log: RunLog, path: str | Path) -> Path | None:
    """Parameter estimates over time, each divided by its true value (Fig. 5); None if none."""
    if "P_hat" not in log.extras:
        return None
    plt = _pyplot()
    P = log.extras["P_hat"]
    true = np.asarray(log.metadata.get("true_parameters", []), dtype=float)
    fig, ax = plt.subplots(figsize=(9, 5))
    if true.size == P.shape[1]:
        keep = np.abs(true) > 1e-9
        for i in np.flatnonzero(keep):
            ax.plot(log.t, P[:, i] / true[i], lw=0.9, label=f"P{i}")
        ax.axhline(1.0, color="k", lw=0.8, ls=":")
        ax.set_ylabel("estimate / true value (nonzero true parameters)")
    else:
        for j in range(P.shape[1]):
            ax.plot(log.t, P[:, j], lw=0.9, label=f"P{j}")
        ax.set_ylabel("estimate (base parameters)")
    ax.set_xlabel("t [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, ncol=4)
    ax.set_title(_title(log) + ": parameter estimates")
    return _save(plt, fig, path)


#: Files written by :func:`plot_runs` into ``out_dir``: quantity -> file name.
RUN_FIGURES = {
    "tracking": "runs_tracking_error.png",
    "force": "runs_force_error.png",
    "torques": "runs_torques.png",
    "tool_path": "runs_tool_path.png",
}

RunLike = RunLog | str | Path


def _logs_and_labels(
    logs_or_paths: RunLike | Sequence[RunLike], labels: Sequence[str] | None
) -> tuple[list[RunLog], list[str]]:
    items = [logs_or_paths] if isinstance(logs_or_paths, (RunLog, str, Path)) else logs_or_paths
    items = list(items)
    if not items:
        raise RunLogError("plot_runs needs at least one run log (a RunLog or an .npz path)")
    logs, names = [], []
    for i, item in enumerate(items):
        if isinstance(item, RunLog):
            log, name = item, str(item.metadata.get("scenario") or f"run {i + 1}")
        elif isinstance(item, (str, Path)):
            log = RunLog.load(item)
            name = str(log.metadata.get("scenario") or Path(item).stem)
        else:
            raise RunLogError(
                f"run {i + 1} must be a RunLog or the path of an .npz run log, got "
                f"{type(item).__name__}"
            )
        logs.append(log)
        names.append(name)
    if labels is not None:
        labels = [str(x) for x in labels]
        if len(labels) != len(logs):
            raise RunLogError(f"{len(labels)} labels for {len(logs)} runs: give one label per run")
        names = labels
    seen: dict[str, int] = {}
    for i, name in enumerate(names):  # the same scenario twice: number them
        if names.count(name) > 1:
            seen[name] = seen.get(name, 0) + 1
            names[i] = f"{name} #{seen[name]}"
    return logs, names


def _tool_frame(log: RunLog) -> str | int:
    constraints = log.metadata.get("constraints") or []
    if not constraints or "frame" not in constraints[0]:
        raise RunLogError("the run log names no constrained frame (metadata 'constraints')")
    return constraints[0]["frame"]


def _robot_of(log: RunLog) -> FlexibleJointRobot:
    """The run's robot rebuilt from the source its log records (kinematics only)."""
    from flexjoint.model.loading import load_robot
    from flexjoint.model.robot import default_drive
    from flexjoint.model.sources import add_frames

    source = log.metadata.get("robot")
    if not isinstance(source, dict) or source.get("kind") in (None, "unknown"):
        raise RunLogError(f"the run log has no usable robot source (metadata 'robot' = {source!r})")
    robot = load_robot(source, default_drive())
    add_frames(robot.model, log.metadata.get("added_frames", ()))  # e.g. an arm's added tool
    return robot


def _tool_paths(log: RunLog, robot: FlexibleJointRobot | None) -> tuple[np.ndarray, np.ndarray]:
    """Tool point (N, 3) [m] by forward kinematics of ``q`` and of ``q_des``."""
    robot = _robot_of(log) if robot is None else robot
    fid = robot.frame_id(_tool_frame(log))
    if log.q.shape[1] != robot.n:
        raise RunLogError(f"the run has {log.q.shape[1]} joints, robot {robot.name!r} {robot.n}")
    data = robot.model.createData()
    out = np.full((2, len(log), 3), np.nan)
    for j, Q in enumerate((log.q, log.q_des)):
        for k, q in enumerate(Q):
            if np.all(np.isfinite(q)):
                pin.framesForwardKinematics(robot.model, data, q)
                out[j, k] = data.oMf[fid].translation
    return out[0], out[1]


def _floor(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 1e-16)


def plot_runs(
    logs_or_paths: RunLike | Sequence[RunLike],
    labels: Sequence[str] | None = None,
    out_dir: str | Path = "figures",
    *,
    robots: Sequence[FlexibleJointRobot | None] | None = None,
) -> list[Path]:
    """Several runs side by side: one figure per quantity, one line (or panel) per run.

    Figures (PNG, file names in :data:`RUN_FIGURES`), each written atomically:

    * tracking error ``max_i |q_i - q_d,i|`` over the independent joints [rad];
    * force error ``max_k |lambda_k - lambda_d,k|`` (units of lambda: N for a plane);
    * torques: ``u`` [N m] per joint, one panel per run;
    * tool path: the constrained frame's position by forward kinematics of the
      logged ``q`` (solid) and of ``q_d`` (dashed) seen from above (x, y) [m], and
      their distance over time [m].

    Parameters
    ----------
    logs_or_paths
        Run logs or paths of ``.npz`` run logs (one, or a sequence).
    labels
        One label per run; default the run's scenario, else the file name
        (or ``run i``); repeated labels are numbered.
    out_dir
        Folder for the figures (made if missing).
    robots
        Per run, the robot for the tool path (None: rebuilt from the source
        the log records). Give it for a robot with frames added in code.

    Returns
    -------
    list of Path
        The figures written, in the order of :data:`RUN_FIGURES`.

    Raises
    ------
    RunLogError
        A path that is not a run log, or labels that do not match the runs.
    FileWriteError
        ``out_dir`` cannot be written.
    """
    logs, names = _logs_and_labels(logs_or_paths, labels)
    if robots is not None and len(robots) != len(logs):
        raise RunLogError(f"{len(robots)} robots for {len(logs)} runs: give one (or None) per run")
    folder = check_output(out_dir, folder=True, what="out_dir")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FileWriteError(f"cannot make out_dir {str(folder)!r}: {exc}", path=folder) from None
    plt = _pyplot()
    title = " vs ".join(names)
    written = []

    fig, ax = plt.subplots(figsize=(9, 5))
    for log, name in zip(logs, names, strict=True):
        idx = [int(i) for i in log.metadata.get("independent", range(log.q.shape[1]))]
        err = np.abs(log.q[:, idx] - log.q_des[:, idx]).max(axis=1) if idx else np.zeros(len(log))
        ax.semilogy(log.t, _floor(err), label=name)
    ax.set(xlabel="t [s]", ylabel="max |q - q_d| [rad] (independent joints)", title=title)
    written.append(_finish(plt, fig, [ax], folder / RUN_FIGURES["tracking"]))

    fig, ax = plt.subplots(figsize=(9, 5))
    for log, name in zip(logs, names, strict=True):
        if log.lam.shape[1]:
            ax.semilogy(log.t, _floor(np.abs(log.lam - log.lam_des).max(axis=1)), label=name)
    ax.set(xlabel="t [s]", ylabel="max |lambda - lambda_d| [N for a plane]", title=title)
    written.append(_finish(plt, fig, [ax], folder / RUN_FIGURES["force"]))

    fig, axes = plt.subplots(len(logs), 1, figsize=(9, 2.6 * len(logs) + 1), squeeze=False)
    for a, log, name in zip(axes[:, 0], logs, names, strict=True):
        joints = log.metadata.get("joint_names", [f"q{i + 1}" for i in range(log.u.shape[1])])
        for i in range(log.u.shape[1]):
            a.plot(log.t, log.u[:, i], lw=0.9, label=str(joints[i]))
        a.set(ylabel="u [N m]", title=name)
    axes[-1, 0].set_xlabel("t [s]")
    written.append(_finish(plt, fig, list(axes[:, 0]), folder / RUN_FIGURES["torques"]))

    fig = plt.figure(figsize=(12, 5))
    top = fig.add_subplot(1, 2, 1, projection="3d")
    dist = fig.add_subplot(1, 2, 2)
    spans = []
    for i, (log, name) in enumerate(zip(logs, names, strict=True)):
        try:
            p, p_d = _tool_paths(log, None if robots is None else robots[i])
        except FlexJointError as exc:
            note = f"{name}: no tool path ({exc})"
            warnings.warn(note, stacklevel=2)
            dist.text(0.02, 0.98 - 0.06 * i, note[:110], transform=dist.transAxes, fontsize=7)
            continue
        line = top.plot(p[:, 0], p[:, 1], p[:, 2], lw=1.2, label=name)[0]
        top.plot(p_d[:, 0], p_d[:, 1], p_d[:, 2], "--", lw=0.8, color=line.get_color())
        dist.semilogy(log.t, _floor(np.linalg.norm(p - p_d, axis=1)), label=name)
        spans.append(np.vstack([p, p_d]))
    if spans:
        pts = np.vstack(spans)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts):  # equal scales on the three axes
            mid, half = pts.mean(axis=0), 0.5 * float(np.ptp(pts, axis=0).max()) + 1e-6
            top.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half))
            top.set_zlim(mid[2] - half, mid[2] + half)
    top.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    top.set_title("tool path by forward kinematics: q (solid), q_d (dashed)", fontsize=9)
    dist.set(xlabel="t [s]", ylabel="|p_tool(q) - p_tool(q_d)| [m]", title=title)
    written.append(_finish(plt, fig, [top, dist], folder / RUN_FIGURES["tool_path"]))
    return written


def _finish(plt: Any, fig: Any, axes: list[Any], path: Path) -> Path:
    for a in axes:
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    return _save(plt, fig, path)


__all__ = ["RUN_FIGURES", "plot_parameters", "plot_response", "plot_runs"]
