"""Parameter sweeps: many runs of a scenario on Dask workers, results in SQLite.

``flexjoint sweep SWEEP.toml --out RESULTS.db`` (or :func:`run_sweep`) runs every
combination of a spec's axes (docs/sweeps.md), resumably; ``flexjoint
sweep-report`` and ``flexjoint sweep-export`` summarise and export the results.

* :mod:`.spec` -- the TOML schema and its validation; :mod:`.axes` -- grids and
  seeded distributions; :mod:`.params` -- what a parameter name reaches;
* :mod:`.store` -- the SQLite database; :mod:`.execute` -- one run on a worker;
  :mod:`.runner` -- the sweep on Dask; :mod:`.report` -- figures and worst runs;
  :mod:`.command` -- the command line.
"""

from __future__ import annotations

from flexjoint.sweeps.errors import SchedulerError, SweepError, SweepSpecError, SweepStoreError
from flexjoint.sweeps.execute import simulate_run
from flexjoint.sweeps.runner import pending, run_sweep
from flexjoint.sweeps.spec import (
    EXAMPLE_TOML,
    Run,
    SweepSpec,
    load_spec,
    parse_spec,
    spec_from_text,
)
from flexjoint.sweeps.store import read_meta, read_runs

__all__ = [
    "EXAMPLE_TOML",
    "Run",
    "SchedulerError",
    "SweepError",
    "SweepSpec",
    "SweepSpecError",
    "SweepStoreError",
    "load_spec",
    "parse_spec",
    "pending",
    "read_meta",
    "read_runs",
    "run_sweep",
    "simulate_run",
    "spec_from_text",
]
