"""A run's verdict and errors in one call: ``fj.summarize(log, system, reference)``.

:func:`summarize` gathers what otherwise takes four imports: the run status and its
reason (:func:`flexjoint.analysis.status.run_status`), the joint tracking and force errors after
settling (:func:`flexjoint.analysis.metrics.run_metrics`), the relative force error and, with a
task-space reference (or a path) and the system, the tool-path error
(:mod:`flexjoint.analysis.taskspace_metrics`). A run that diverged or stopped says so, with its
time, in :attr:`RunSummary.stopped`, and its errors are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from flexjoint.analysis.status import DEFAULT_SETTLE
from flexjoint.loop.errors import RunLogError
from flexjoint.loop.runlog import RunLog


@dataclass(frozen=True)
class RunSummary:
    """The verdict and errors of one run.

    Attributes
    ----------
    status, reason
        The run status (``"stable"``, ``"not settled"``, ..., ``"diverged at t = ... s"``)
        and why, with the measured values and tolerances.
    settle
        Start of the window the errors are measured on [s].
    max_tracking_error
        ``max |q - q_d|`` after ``settle`` [rad or m].
    max_force_error
        ``max |lambda - lambda_d|`` after ``settle`` [units of lambda].
    relative_force_error
        ``max |lambda - lambda_d| / max |lambda_d|`` after ``settle`` (NaN if undefined:
        no force, ``lambda_d = 0``, or a stopped run).
    tool_path_error
        Largest tool-to-path distance after ``settle`` [m] (NaN without a reference).
    stopped
        Why the run stopped early, and when; None for a completed run.
    """

    status: str
    reason: str
    settle: float
    max_tracking_error: float
    max_force_error: float
    relative_force_error: float
    tool_path_error: float
    stopped: str | None

    def __post_init__(self) -> None:
        if not isinstance(self.status, str) or not math.isfinite(self.settle):
            raise RunLogError(f"a run summary needs a status and a finite settle, got {self!r}")


def summarize(
    log: RunLog, system: Any = None, reference: Any = None, settle: float | None = None
) -> RunSummary:
    """The :class:`RunSummary` of ``log``.

    Parameters
    ----------
    log
        The run.
    system
        The system (or robot) it ran (for the tool-path error; the plant's).
    reference
        A task-space reference or path (``position(t)``); with ``system``, the
        tool-path error is measured.
    settle
        Start of the settle window [s]; default the run's own (``metadata["settle"]``,
        set by ``flexjoint simulate``), else 3 s.
    """
    from flexjoint.analysis.metrics import run_metrics
    from flexjoint.analysis.taskspace_metrics import (
        relative_force_error,
        stopped_at,
        tool_path_error,
    )

    if settle is None:
        settle = float(log.metadata.get("settle", DEFAULT_SETTLE))
    m = run_metrics(log, settle)
    stopped = stopped_at(log)
    nan = float("nan")
    rel = path = nan
    if stopped is None:
        try:
            rel = relative_force_error(log, m.settle)
        except RunLogError:
            rel = nan  # no force, or lambda_d = 0: undefined
        if reference is not None and system is not None:
            path = tool_path_error(log, system, reference, settle=m.settle)
    return RunSummary(
        status=m.status,
        reason=m.reason,
        settle=m.settle,
        max_tracking_error=m.max_tracking_error if stopped is None else nan,
        max_force_error=m.max_force_error if stopped is None else nan,
        relative_force_error=rel,
        tool_path_error=path,
        stopped=stopped,
    )


__all__ = ["RunSummary", "summarize"]
