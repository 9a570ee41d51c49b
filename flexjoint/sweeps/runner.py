"""Running a sweep: :func:`run_sweep` on Dask workers, each finished run one database row.

The order of the checks is what makes a bad sweep cheap and a stopped one safe:
the spec is validated and the database checked (foreign, of another spec,
unwritable) before anything starts; the first run of each scenario is built here
(an unknown option fails now, not on every worker); the scheduler is reached
(or local workers started) before the database is written. Then every run not
yet in the database is submitted, in batches of runs (:func:`batch_size`: a few batches per
worker, at most :data:`MAX_BATCH` runs each, so that the per-task overhead of Dask is
shared and a worker reuses the builds its runs share); each batch's results are written
as they arrive (one transaction), so a sweep killed at any moment resumes with the runs
it missed. The sweep's own costs (its wall time, the time spent writing results) are
kept in the database's ``meta`` table (``last_sweep``) for ``flexjoint sweep-report``.

A worker that dies mid-run: the Dask scheduler runs the task again elsewhere
while its count of deaths is at most ``distributed.scheduler.allowed-failures``;
the local cluster sets that to 1 (one retry), and for your own scheduler start it
with ``DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=1`` for the same policy
(docs/scaling.md). A run whose workers died beyond that is recorded as failed
with the reason.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import threading
import time
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from flexjoint.exceptions import FlexJointError
from flexjoint.sweeps.errors import SchedulerError, SweepSpecError
from flexjoint.sweeps.execute import build_run, execute_batch
from flexjoint.sweeps.probe import check_timeout, probe_scheduler
from flexjoint.sweeps.spec import Run, SweepSpec, load_spec
from flexjoint.sweeps.store import SweepStore, check_spec, read_runs
from flexjoint.sweeps.validate import check_runs, check_spec_parameters

#: Seconds to wait for a scheduler given by address.
CONNECT_TIMEOUT = 10.0
#: Most runs in one Dask task.
MAX_BATCH = 20
#: Fewest tasks each worker should get (when there are runs enough).
BATCHES_PER_WORKER = 4


def batch_size(runs: int, workers: int) -> int:
    """Runs per task: ``runs / (workers x BATCHES_PER_WORKER)``, within ``1..MAX_BATCH``."""
    return max(1, min(MAX_BATCH, runs // max(1, workers * BATCHES_PER_WORKER)))


class SweepProgress:
    """Runs done, failed, elapsed and ETA on stderr (a bar on a terminal, lines otherwise)."""

    def __init__(self, total: int, enabled: bool | None = None, stream: TextIO | None = None):
        self.stream = stream or sys.stderr
        self.total = total
        self.tty = self.stream.isatty()
        self.enabled = self.tty if enabled is None else enabled
        self.start = time.perf_counter()
        self.done = 0
        self.failed = 0
        self._last = 0.0

    def update(self, failed: bool) -> None:
        """Count one finished run."""
        self.done += 1
        self.failed += int(failed)
        now = time.perf_counter()
        if not self.enabled:
            return
        if now - self._last < (0.2 if self.tty else 10.0) and self.done < self.total:
            return
        self._last = now
        elapsed = now - self.start
        eta = elapsed / self.done * (self.total - self.done)
        frac = self.done / self.total if self.total else 1.0
        text = (
            f"{self.done}/{self.total} runs, {self.failed} failed, {elapsed:5.0f} s elapsed, "
            f"ETA {eta:5.0f} s"
        )
        if self.tty:
            self.stream.write(f"\r[{'#' * int(30 * frac):<30}] {text}")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()


def preflight(spec: SweepSpec, runs: Sequence[Run]) -> None:
    """Build the first run of each scenario here: unknown options fail before the sweep."""
    for scenario in spec.scenarios:
        first = next((r for r in runs if r.scenario == scenario), None)
        if first is None:
            continue
        try:
            build_run(scenario, spec.duration, first.params)
        except FlexJointError as exc:
            raise SweepSpecError(
                f"the first run of scenario {scenario!r} (parameters {first.params}) cannot be "
                f"built: {exc}"
            ) from None


def connect(workers: int | None, scheduler: str | None, timeout: float = CONNECT_TIMEOUT):
    """A Dask client (and the local cluster it owns, or None), or a :class:`SchedulerError`."""
    if scheduler:
        timeout = check_timeout(timeout)
        left = probe_scheduler(scheduler, timeout)  # within the deadline, or "not a Dask ..."
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return _client_within(Client, scheduler, left), None
        except TypeError as exc:  # tls:// without a TLS configuration, among others
            raise SchedulerError(
                f"cannot connect to the Dask scheduler {scheduler!r}: {exc} (a tls:// address "
                "needs Dask's TLS settings, docs/scaling.md); nothing was written"
            ) from None
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerError(
                f"cannot reach the Dask scheduler {scheduler!r} within {timeout:g} s "
                f"({type(exc).__name__}: {exc}); start one (`dask scheduler`, docs/scaling.md) "
                "or drop --scheduler to use local workers; nothing was written"
            ) from None
    n = (os.cpu_count() or 1) if workers is None else workers
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    return Client(cluster), cluster


def _client_within(Client: Any, address: str, timeout: float) -> Any:
    """``Client(address)``, given up after ``timeout`` [s] even if its handshake hangs."""
    box: dict[str, Any] = {}

    def make() -> None:
        try:
            box["client"] = Client(address, timeout=timeout)
        except BaseException as exc:  # handed to the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=make, daemon=True, name="flexjoint-connect")
    thread.start()
    thread.join(timeout)
    if "error" in box:
        raise box["error"]
    if "client" not in box:
        raise TimeoutError(f"no answer from {address!r} within {timeout:g} s")
    return box["client"]


def _failed(reason: str) -> dict[str, Any]:
    return {"status": "failed", "reason": reason, "error": reason}


def _execute_all(
    client: Any, spec: SweepSpec, todo: Sequence[Run], store: SweepStore, bar
) -> dict[str, Any]:
    """Run ``todo`` in batches, writing each batch's rows as it arrives; the sweep's costs."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    start = time.perf_counter()
    token = uuid.uuid4().hex[:8]
    workers = max(1, sum(client.nthreads().values()))
    size = batch_size(len(todo), workers)
    futures = {}
    for i in range(0, len(todo), size):
        batch = list(todo[i : i + size])
        tasks = [
            {
                "scenario": run.scenario,
                "duration": spec.duration,
                "settle": spec.settle,
                "params": run.params,
            }
            for run in batch
        ]
        key = f"flexjoint-runs-{batch[0].run_id}-{len(batch)}-{token}"
        futures[client.submit(execute_batch, tasks, key=key, pure=False)] = batch
    writing = 0.0
    try:
        for fut in as_completed(futures):
            batch = futures[fut]
            try:
                results = fut.result()
            except KilledWorker as exc:
                results = [
                    _failed(
                        f"the worker running it died, and again on the retry (KilledWorker: {exc})"
                    )
                ] * len(batch)
            except Exception as exc:  # the task could not run at all
                results = [_failed(f"{type(exc).__name__}: {exc}")] * len(batch)
            if len(results) != len(batch):  # not execute_batch's answer
                results = [_failed(f"the task returned {len(results)} rows for {len(batch)}")]
                results *= len(batch)
            t = time.perf_counter()
            rows = [
                (r.run_id, r.index, r.scenario, r.params, res)
                for r, res in zip(batch, results, strict=True)
            ]
            store.add_many(rows)
            writing += time.perf_counter() - t
            for res in results:
                bar.update(res.get("status") == "failed")
    except BaseException:
        client.cancel(list(futures))
        raise
    return {
        "runs": len(todo),
        "workers": workers,
        "batch": size,
        "wall_s": time.perf_counter() - start,
        "store_s": writing,
    }


def run_sweep(
    spec: SweepSpec | str | Path,
    db: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    fresh: bool = False,
    progress: bool | None = None,
    timeout: float = CONNECT_TIMEOUT,
    max_runs: int | None = None,
) -> Any:
    """Run every run of ``spec`` not yet in ``db``; the whole ``runs`` table as a DataFrame.

    Parameters
    ----------
    spec
        A :class:`~flexjoint.sweeps.spec.SweepSpec` or the path of its TOML file.
    db
        The SQLite file of the results (created; resumed if it holds this spec).
    workers
        Local worker processes (default: the number of CPUs); ignored with ``scheduler``.
    scheduler
        Address of a running Dask scheduler (``"tcp://HOST:PORT"``).
    fresh
        Discard the runs of a database that holds another spec (else refused).
    progress
        Progress on stderr (None: on a terminal only).
    timeout
        Seconds to wait for ``scheduler`` [s] (finite, > 0).
    max_runs
        Refuse a spec of more runs than this (default :data:`~.spec.MAX_RUNS`).

    Returns
    -------
    pandas.DataFrame
        One row per run (:mod:`~flexjoint.sweeps.store`'s columns), by ``run_index``.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)):
        raise SweepSpecError(f"workers must be an integer >= 1, got {workers!r}")
    if workers is not None and workers < 1:
        raise SweepSpecError(f"workers (--workers) must be >= 1, got {workers!r}")
    timeout = check_timeout(timeout)
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    todo, _ = pending(spec, db, fresh, max_runs)
    if todo:
        preflight(spec, todo)
    client, cluster = connect(workers, scheduler, timeout) if todo else (None, None)
    try:
        with SweepStore(db, spec.canonical(), spec.parameters, fresh) as store:
            if todo:
                bar = SweepProgress(len(todo), progress)
                try:
                    costs = _execute_all(client, spec, todo, store, bar)
                finally:
                    bar.close()
                store.set_meta("last_sweep", json.dumps(costs))
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return read_runs(db)


def pending(
    spec: SweepSpec, db: str | Path, fresh: bool = False, max_runs: int | None = None
) -> tuple[list[Run], int]:
    """The runs still to do and the number already in ``db`` (nothing written).

    With ``fresh`` every run is to do (the database's runs will be discarded); a
    spec of more than ``max_runs`` runs (default :data:`~.spec.MAX_RUNS`) is refused
    before any run is made.
    """
    spec.check_size(max_runs)
    check_spec_parameters(spec)
    runs = spec.runs(max_runs)
    check_runs(runs)
    meta = check_spec(db, spec.canonical(), fresh)
    done: set[str] = set()
    if meta is not None and not fresh:
        done = set(read_runs(db)["run_id"])
    return [r for r in runs if r.run_id not in done], len(done)


__all__ = [
    "BATCHES_PER_WORKER",
    "CONNECT_TIMEOUT",
    "MAX_BATCH",
    "batch_size",
    "SweepProgress",
    "connect",
    "pending",
    "preflight",
    "run_sweep",
]
