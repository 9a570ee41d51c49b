"""Sweeps on real Dask clusters: local workers, and a scheduler + two workers on 127.0.0.1.

The external cluster is started here (``python -m dask scheduler`` / ``dask worker``
subprocesses on random free ports, with one retry of a dead worker's task:
``DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=1``) and stopped at the end. Its
workers are killed on purpose mid-run; the sweep process itself is killed with
SIGKILL mid-sweep and resumed. The user builders are tests/sweep_builders.py.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from flexjoint.analysis.metrics import run_metrics
from flexjoint.sweeps import pending, run_sweep, simulate_run, spec_from_text
from flexjoint.sweeps.errors import SchedulerError, SweepSpecError
from flexjoint.sweeps.report import run_costs
from flexjoint.sweeps.runner import BATCHES_PER_WORKER, MAX_BATCH, batch_size
from flexjoint.sweeps.store import read_meta

ROOT = Path(__file__).resolve().parents[1]
ENV = dict(
    os.environ,
    PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests")]),
    DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="1",
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_workers(address: str, n: int) -> None:
    from distributed import Client

    with Client(address, timeout=30) as client:
        client.wait_for_workers(n, timeout=90)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A Dask scheduler and two (nanny) workers on 127.0.0.1; yields the address."""
    logs = tmp_path_factory.mktemp("dask-logs")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs: list[subprocess.Popen] = []

    def start(args: list[str], name: str) -> None:
        with open(logs / f"{name}.log", "w") as log:
            procs.append(
                subprocess.Popen(
                    [sys.executable, "-m", "dask", *args],
                    env=ENV,
                    stdout=log,
                    stderr=subprocess.STDOUT,
                    start_new_session=True,
                )
            )

    try:
        start(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], "s")
        for i in range(2):
            start(
                ["worker", address, "--nthreads", "1", "--host", "127.0.0.1"]
                + ["--no-dashboard", "--name", f"w{i}"],
                f"w{i}",
            )
        wait_workers(address, 2)
        yield address
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def _spec(scenario: str, duration: float, settle: float, axes: str, fixed: str = "") -> str:
    return (
        f"[sweep]\nscenario = {json.dumps(scenario)}\nduration = {duration}\nsettle = {settle}\n"
        f"[fixed]\n{fixed}\n{axes}"
    )


def _rows(db: Path) -> list[tuple]:
    con = sqlite3.connect(db)
    try:
        return con.execute("SELECT * FROM runs ORDER BY run_index").fetchall()
    except sqlite3.OperationalError:  # not created yet
        return []
    finally:
        con.close()


@pytest.mark.slow  # a real Dask cluster
def test_local_workers_match_runs_made_one_by_one(tmp_path) -> None:
    spec = spec_from_text(
        _spec(
            ["iris-known", "iris-nonadaptive"],
            0.4,
            0.2,
            '[axes."model.size"]\nvalues = [0.0, 0.3]\n',
        )
    )
    db = tmp_path / "r.db"
    df = run_sweep(spec, db, workers=2, progress=False)
    assert len(df) == 4 and df["error"].isna().all()
    assert df["worker"].str.startswith("tcp://127.0.0.1").all()
    for run in spec.runs():  # the slow obvious reference: the same run here, alone
        row = df[df["run_id"] == run.run_id].iloc[0]
        m = run_metrics(simulate_run(run.scenario, spec.duration, run.params), spec.settle)
        assert row["max_tracking_error"] == m.max_tracking_error
        assert row["max_force_error"] == m.max_force_error
        assert row["max_input"] == m.max_input
        assert row["status"] == m.status
    # known model at size 0 and the wrong one at 0.3 differ; size 0 makes nonadaptive known
    by = {(r.scenario, r._asdict()["_4"]): r for r in df.itertuples()}
    assert (
        by[("iris-known", 0.0)].max_tracking_error
        == by[("iris-nonadaptive", 0.0)].max_tracking_error
    )
    # the sweep's costs: every run timed, the sweep's own record kept for the report
    assert (df["sim_s"] > 0).all() and (df["sim_s"] <= df["wall_s"]).all()
    costs = run_costs(df, read_meta(db)["last_sweep"])
    assert set(costs) == {"simulation", "overhead", "outside", "store"}
    assert all(v >= 0 for v in costs.values())
    # nothing left to do: a second call runs nothing and returns the same table
    assert pending(spec, db) == ([], 4)
    again = run_sweep(spec, db, workers=2, progress=False)
    assert again.equals(df)


@pytest.mark.slow  # a real Dask cluster
def test_a_killed_worker_s_run_is_retried(cluster, tmp_path) -> None:
    marker = tmp_path / "hang"
    spec = spec_from_text(
        _spec(
            "sweep_builders:hang_once",
            0.3,
            0.1,
            '[axes."option.tag"]\nvalues = [0, 1, 2, 3, 4, 5]\n',
            f'"option.marker" = "{marker}"',
        )
    )
    db = tmp_path / "r.db"
    result: dict = {}
    thread = threading.Thread(
        target=lambda: result.update(df=run_sweep(spec, db, scheduler=cluster, progress=False))
    )
    thread.start()
    deadline = time.monotonic() + 60
    while not marker.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(int(marker.read_text()), signal.SIGKILL)  # the worker running tag 0, mid-run
    thread.join(timeout=120)
    df = result["df"]
    assert len(df) == 6 and df["error"].isna().all()
    assert (df["status"] != "failed").all()
    attempts = (tmp_path / "hang.attempts").read_text().split()
    assert len(attempts) == 2 and attempts[0] == marker.read_text() != attempts[1]
    wait_workers(cluster, 2)


@pytest.mark.slow  # a real Dask cluster
def test_a_run_whose_workers_die_twice_is_recorded_failed(cluster, tmp_path) -> None:
    marker = tmp_path / "die"
    spec = spec_from_text(
        _spec(
            "sweep_builders:die",
            0.3,
            0.1,
            '[axes."option.tag"]\nvalues = [0, 1]\n',
            f'"option.marker" = "{marker}"',
        )
    )
    df = run_sweep(spec, tmp_path / "r.db", scheduler=cluster, progress=False)
    dead = df[df["option.tag"] == 0].iloc[0]
    assert dead["status"] == "failed"
    assert "died" in dead["error"] and "KilledWorker" in dead["error"]
    assert len((tmp_path / "die.attempts").read_text().split()) == 2  # one retry, no more
    assert df[df["option.tag"] == 1]["error"].isna().all()
    wait_workers(cluster, 2)


@pytest.mark.slow  # a real Dask cluster
def test_kill_9_mid_sweep_then_resume(cluster, tmp_path) -> None:
    marker = tmp_path / "slow"
    text = _spec(
        "sweep_builders:slow",
        0.3,
        0.1,
        f'[axes."option.tag"]\nvalues = {list(range(24))}\n',
        f'"option.marker" = "{marker}"\n"option.pause" = 0.25',
    )
    (tmp_path / "s.toml").write_text(text)
    db = tmp_path / "r.db"
    proc = subprocess.Popen(
        [sys.executable, "-m", "flexjoint.cli", "sweep", str(tmp_path / "s.toml")]
        + ["--out", str(db), "--scheduler", cluster, "--no-progress"],
        env=ENV,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 90
        while len(_rows(db)) < 4 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    before = _rows(db)
    assert 4 <= len(before) < 24, "the sweep was not killed mid-way"
    spec = spec_from_text(text)
    todo, done = pending(spec, db)
    assert done == len(before) and len(todo) == 24 - len(before)
    df = run_sweep(spec, db, scheduler=cluster, progress=False)
    after = _rows(db)
    assert len(after) == 24 == len({r[0] for r in after}) == len(df)
    assert set(before) <= set(after)  # the rows written before the kill are unchanged
    for row in before:  # ...and their runs were not run again
        tag = int(json.loads(row[-1])["option.tag"])
        assert len((tmp_path / f"slow.{tag}.attempts").read_text().split()) == 1
    assert df["error"].isna().all()


def test_unreachable_scheduler_fails_fast_and_writes_nothing(tmp_path) -> None:
    spec = spec_from_text(_spec("iris-known", 0.3, 0.1, '[axes."model.size"]\nvalues = [0.1]\n'))
    db = tmp_path / "r.db"
    address = f"tcp://127.0.0.1:{free_port()}"
    start = time.monotonic()
    with pytest.raises(
        SchedulerError, match=f"cannot reach the Dask scheduler '{address}' within 2 s"
    ):
        run_sweep(spec, db, scheduler=address, timeout=2.0, progress=False)
    assert time.monotonic() - start < 20
    assert not db.exists()


def test_bad_worker_count(tmp_path) -> None:
    spec = spec_from_text(_spec("iris-known", 0.3, 0.1, '[axes."model.size"]\nvalues = [0.1]\n'))
    for workers in (0, -2, 1.5):
        with pytest.raises(SweepSpecError, match=f"workers .*>= 1, got {workers}"):
            run_sweep(spec, tmp_path / "r.db", workers=workers, progress=False)
    assert not (tmp_path / "r.db").exists()


def test_unknown_option_fails_before_anything_runs(tmp_path) -> None:
    spec = spec_from_text(_spec("iris-known", 0.3, 0.1, '[axes."option.speed"]\nvalues = [1]\n'))
    db = tmp_path / "r.db"
    with pytest.raises(SweepSpecError, match="does not take option.*speed"):
        run_sweep(spec, db, workers=1, progress=False)
    assert not db.exists()
    spec = spec_from_text(
        _spec("no_such_module:build", 0.3, 0.1, '[axes."model.size"]\nvalues = [0.1]\n')
    )
    with pytest.raises(SweepSpecError, match="cannot import module 'no_such_module'"):
        run_sweep(spec, db, workers=1, progress=False)
    assert not db.exists()


@pytest.mark.parametrize(
    ("runs", "workers", "size"),
    [(1000, 2, MAX_BATCH), (100, 2, 12), (4, 2, 1), (1, 8, 1), (10**5, 64, MAX_BATCH)],
)
def test_batches_give_each_worker_a_few_tasks(runs, workers, size) -> None:
    assert batch_size(runs, workers) == size
    assert size == 1 or runs / size >= workers * BATCHES_PER_WORKER


def test_progress_lines_with_eta() -> None:
    import io

    from flexjoint.sweeps.runner import SweepProgress

    stream = io.StringIO()
    bar = SweepProgress(4, enabled=True, stream=stream)
    for failed in (False, True, False, False):
        bar.update(failed)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("1/4 runs, 0 failed,") and "ETA" in lines[0]
    assert lines[-1].startswith("4/4 runs, 1 failed,") and lines[-1].endswith("ETA     0 s")
    quiet = io.StringIO()
    off = SweepProgress(2, enabled=False, stream=quiet)
    off.update(False)
    off.update(False)
    assert quiet.getvalue() == ""
