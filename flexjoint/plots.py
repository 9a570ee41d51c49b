"""Figures of a run (matplotlib, Agg): tracking, force, torques, parameter estimates."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import FileWriteError
from .files import write_with
from .runlog import RunLog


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


__all__ = ["plot_parameters", "plot_response"]
