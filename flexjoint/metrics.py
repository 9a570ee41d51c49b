"""Scalar summaries of a run: the metrics table of ``flexjoint reproduce``."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .files import write_text
from .runlog import RunLog


@dataclass(frozen=True)
class RunMetrics:
    """Summary of one run.

    Attributes
    ----------
    scenario
        Scenario name.
    max_tracking_error
        max |q - q_d| over all joints after ``settle`` [rad] (NaN if the run ended before).
    max_force_error
        max |lambda - lambda_d| after ``settle`` (NaN likewise).
    max_input
        max |u| over the run [N m].
    max_drift
        max |Psi| over the run (constraint drift).
    status
        ``"stable"``, ``"diverged at t = ... s"``, ``"interrupted at t = ... s"`` or
        ``"failed at t = ... s"`` (a run stopped by Ctrl-C or an error).
    duration
        Simulated time reached [s].
    """

    scenario: str
    max_tracking_error: float
    max_force_error: float
    max_input: float
    max_drift: float
    status: str
    duration: float


def _max_abs(a: np.ndarray) -> float:
    return float(np.max(np.abs(a))) if a.size else float("nan")


def run_metrics(log: RunLog, settle: float = 3.0) -> RunMetrics:
    """Compute :class:`RunMetrics` from a log; ``settle`` [s] starts the error window."""
    after = log.t > settle
    status = "stable"
    if log.diverged:
        status = f"diverged at t = {float(log.metadata.get('diverged_at', log.t[-1])):.3f} s"
    elif log.status in ("interrupted", "failed"):
        end = float(log.t[-1]) if len(log) else 0.0
        status = f"{log.status} at t = {float(log.metadata.get('stopped_at', end)):.3f} s"
    return RunMetrics(
        scenario=str(log.metadata.get("scenario", "")),
        max_tracking_error=_max_abs(log.q[after] - log.q_des[after]),
        max_force_error=_max_abs(log.lam[after] - log.lam_des[after]),
        max_input=_max_abs(log.u),
        max_drift=_max_abs(log.psi),
        status=status,
        duration=float(log.t[-1]) if len(log) else 0.0,
    )


def markdown_table(rows: Sequence[RunMetrics], settle: float = 3.0) -> str:
    """The metrics as a Markdown table."""
    head = (
        f"| scenario | max abs(q - q_d) after {settle:g} s [rad] | max abs(lambda - lambda_d) "
        f"after {settle:g} s | max abs(u) [N m] | max constraint drift | status |\n"
        "| --- | --- | --- | --- | --- | --- |\n"
    )

    def f(x: float) -> str:
        return "n/a" if not np.isfinite(x) else f"{x:.3g}"

    body = "".join(
        f"| {r.scenario} | {f(r.max_tracking_error)} | {f(r.max_force_error)} | "
        f"{f(r.max_input)} | {f(r.max_drift)} | {r.status} |\n"
        for r in rows
    )
    return head + body


def write_metrics(
    rows: Sequence[RunMetrics], folder: Path, settle: float = 3.0
) -> tuple[Path, Path]:
    """Write ``metrics.md`` and ``metrics.json`` into ``folder`` (each atomically)."""
    folder = Path(folder)
    md = write_text(folder / "metrics.md", markdown_table(rows, settle))
    js = folder / "metrics.json"
    data = [
        {
            k: (None if isinstance(v, float) and not np.isfinite(v) else v)
            for k, v in asdict(r).items()
        }
        for r in rows
    ]
    write_text(js, json.dumps(data, indent=2))
    return md, js


__all__ = ["RunMetrics", "markdown_table", "run_metrics", "write_metrics"]
