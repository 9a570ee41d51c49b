"""Scalar summaries of a run: the metrics table of ``flexjoint reproduce``.

The status of a run is computed here, from its log (:func:`flexjoint.analysis.status.run_status`):
the log's metadata key ``status`` says how the simulation ended (``"completed"``,
``"diverged"``, ...); :attr:`RunMetrics.status` says what the closed loop did in the
settle window (``"stable"`` only when its errors settled; docs/arms_loading.md).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from flexjoint.analysis.status import (
    DEFAULT_SETTLE,
    SettleTolerances,
    check_settle,
    input_chatter,
    run_status,
)
from flexjoint.analysis.taskspace_metrics import relative_force_error, tool_path_error
from flexjoint.files import write_text
from flexjoint.loop.runlog import RunLog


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
        max |lambda - lambda_d| after ``settle`` [N] (NaN likewise).
    max_input
        max |u| over the run [N m].
    max_drift
        max |Psi| over the run (constraint drift).
    status
        ``"stable"``, ``"not settled"``, ``"oscillating"``, ``"chattering"``, ``"too
        short"`` (:func:`flexjoint.analysis.status.run_status`), or ``"diverged at t = ... s"``,
        ``"interrupted at t = ... s"``, ``"failed at t = ... s"`` (a stopped run).
    duration
        Simulated time reached [s].
    settle
        Start of the window the errors and the status are judged on [s].
    reason
        The status in words, with the measured values and tolerances.
    max_input_step
        Largest tick-to-tick change of any ``u`` after ``settle`` [N m] (NaN if none).
    """

    scenario: str
    max_tracking_error: float
    max_force_error: float
    max_input: float
    max_drift: float
    status: str
    duration: float
    settle: float = DEFAULT_SETTLE
    reason: str = ""
    max_input_step: float = float("nan")


def _max_abs(a: np.ndarray) -> float:
    return float(np.max(np.abs(a))) if a.size else float("nan")


def run_metrics(
    log: RunLog, settle: float = DEFAULT_SETTLE, tolerances: SettleTolerances | None = None
) -> RunMetrics:
    """Compute :class:`RunMetrics` from a log.

    Parameters
    ----------
    log
        The run log.
    settle
        Start of the settle window [s] (default 3 s, the paper's).
    tolerances
        What "settled" means for the status (default :class:`SettleTolerances`).
    """
    settle = check_settle(settle)
    status, reason = run_status(log, settle, tolerances)
    after = log.t > settle
    u_after = log.u[after]
    return RunMetrics(
        scenario=str(log.metadata.get("scenario", "")),
        max_tracking_error=_max_abs(log.q[after] - log.q_des[after]),
        max_force_error=_max_abs(log.lam[after] - log.lam_des[after]),
        max_input=_max_abs(log.u),
        max_drift=_max_abs(log.psi),
        status=status,
        duration=float(log.t[-1]) if len(log) else 0.0,
        settle=settle,
        reason=reason,
        max_input_step=input_chatter(u_after)[0] if len(u_after) >= 2 else float("nan"),
    )


def markdown_table(rows: Sequence[RunMetrics]) -> str:
    """The metrics as a Markdown table; the header names the settle time the rows used.

    Rows judged with different settle times name theirs in the scenario column.
    """
    used = sorted({r.settle for r in rows})
    after = f"after {used[0]:g} s" if len(used) == 1 else "after settle"
    head = (
        f"| scenario | max abs(q - q_d) {after} [rad] | max abs(lambda - lambda_d) "
        f"{after} [N] | max abs(u) [N m] | max constraint drift | status {after} |\n"
        "| --- | --- | --- | --- | --- | --- |\n"
    )

    def f(x: float) -> str:
        return "n/a" if not np.isfinite(x) else f"{x:.3g}"

    def name(r: RunMetrics) -> str:
        return r.scenario if len(used) == 1 else f"{r.scenario} (settle {r.settle:g} s)"

    body = "".join(
        f"| {name(r)} | {f(r.max_tracking_error)} | {f(r.max_force_error)} | "
        f"{f(r.max_input)} | {f(r.max_drift)} | {r.status} |\n"
        for r in rows
    )
    return head + body


def write_metrics(rows: Sequence[RunMetrics], folder: Path) -> tuple[Path, Path]:
    """Write ``metrics.md`` and ``metrics.json`` into ``folder`` (each atomically)."""
    folder = Path(folder)
    md = write_text(folder / "metrics.md", markdown_table(rows))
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


__all__ = [
    "RunMetrics",
    "markdown_table",
    "relative_force_error",
    "run_metrics",
    "tool_path_error",
    "write_metrics",
]
