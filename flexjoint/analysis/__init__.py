"""The analysis layer: verdicts, metrics and figures of run logs.

* :mod:`.status` -- a run's verdict (stable, oscillating, chattering, diverged);
* :mod:`.metrics` -- the tables of ``flexjoint reproduce``;
* :mod:`.taskspace_metrics` -- tool-path and force errors;
* :mod:`.summary` -- :func:`summarize` (one object with all of it);
* :mod:`.plots` -- figures (matplotlib, imported on use).
"""

from flexjoint.analysis.summary import RunSummary, summarize
from flexjoint.analysis.taskspace_metrics import relative_force_error, tool_path_error

__all__ = ["RunSummary", "relative_force_error", "summarize", "tool_path_error"]
