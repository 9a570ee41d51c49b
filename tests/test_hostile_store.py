"""Hostile sweep databases: read-only media, URI-special names, damage, full disks, kill -9.

The databases are real SQLite files; the rows are written by ``SweepStore`` with
results made up here (no simulation), so each case is fast. Read-only media and
full disks are real filesystems (a tmpfs mounted for the test, remounted
read-only); kill -9 and concurrent writers are real processes.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hostile_fixtures import check, read_only_media, small_filesystem

from flexjoint.cli import main
from flexjoint.files import FileWriteError
from flexjoint.sweeps import read_meta, read_runs, spec_from_text
from flexjoint.sweeps.errors import SweepStoreError
from flexjoint.sweeps.report import write_report
from flexjoint.sweeps.store import SweepStore, check_spec

ROOT = Path(__file__).resolve().parents[1]
TEXT = """
[sweep]
scenario = "iris-known"
duration = 1.0
settle = 0.5
[axes."model.size"]
values = [0.1, 0.2, 0.3]
"""
SWEEP = spec_from_text(TEXT)


def fake_db(path: Path, status: str = "stable", close: bool = True) -> Path:
    """A sweep database of :data:`SWEEP` with every run written (made-up metrics)."""
    store = SweepStore(path, SWEEP.canonical(), SWEEP.parameters)
    for i, r in enumerate(SWEEP.runs()):
        failed = status == "failed"
        result = {
            "status": status,
            "reason": "boom" if failed else "settled",
            "error": "SimulationError: boom" if failed else None,
            "max_tracking_error": None if failed else 1e-4 * (i + 1),
            "max_force_error": None if failed else 0.01,
            "max_input": None if failed else 2.0,
        }
        store.add(r.run_id, r.index, r.scenario, r.params, result)
    if close:
        store.close()
    return path


def cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert "Traceback" not in out.err + out.out and "internal error" not in out.err, out.err
    return code, out.out, out.err


# ------------------------------------------------------------ read-only media
@pytest.fixture
def shared(tmp_path):
    """A good database on read-only media (its folder cannot be written)."""
    db = fake_db(tmp_path / "src" / "results.db") if (tmp_path / "src").mkdir() is None else None
    assert db is not None
    with read_only_media(tmp_path / "ro", [db]) as folder:
        yield folder / "results.db"


def test_report_of_a_read_only_database(shared, tmp_path, capsys):
    code, out, _ = cli(capsys, "sweep-report", shared, "--out", tmp_path / "rep")
    assert code == 0 and "report.md" in out
    assert "3 runs of 3 in the spec" in (tmp_path / "rep" / "report.md").read_text()


def test_export_of_a_read_only_database(shared, tmp_path, capsys):
    code, _, _ = cli(capsys, "sweep-export", shared, "--csv", tmp_path / "r.csv")
    assert code == 0 and len((tmp_path / "r.csv").read_text().splitlines()) == 4


def test_a_sweep_into_a_read_only_folder_names_it(shared, tmp_path):
    err = check(lambda: check_spec(shared, SWEEP.canonical()), SweepStoreError, str(shared))
    assert "read-only" in str(err) and "sweep-report" in str(err)


def test_a_new_database_in_a_read_only_folder(shared):
    new = shared.parent / "new.db"
    check(lambda: check_spec(new, SWEEP.canonical()), SweepStoreError, str(new), "not writable")


def test_a_wal_database_still_open_on_read_only_media(tmp_path, capsys):
    (tmp_path / "src").mkdir()
    src = tmp_path / "src" / "live.db"
    store = SweepStore(src, SWEEP.canonical(), SWEEP.parameters)  # open: rows in the WAL
    r = SWEEP.runs()[0]
    store.add(r.run_id, 0, r.scenario, r.params, {"status": "stable"})
    files = [p for p in src.parent.iterdir()]
    assert Path(f"{src}-wal").stat().st_size > 0
    try:
        with read_only_media(tmp_path / "ro", files) as folder:
            df = read_runs(folder / "live.db")
            assert list(df["run_id"]) == [r.run_id]
    finally:
        store.close()


def test_pending_wal_without_its_shm_on_read_only_media(tmp_path):
    (tmp_path / "src").mkdir()
    src = tmp_path / "src" / "live.db"
    store = SweepStore(src, SWEEP.canonical(), SWEEP.parameters)
    r = SWEEP.runs()[0]
    store.add(r.run_id, 0, r.scenario, r.params, {"status": "stable"})
    try:
        with read_only_media(tmp_path / "ro", [src, Path(f"{src}-wal")]) as folder:
            err = check(lambda: read_runs(folder / "live.db"), SweepStoreError, "live.db")
            assert "read-only" in str(err) and "-wal" in str(err)
    finally:
        store.close()


# ------------------------------------------------------------ names special to URIs
NAMES = ["run#2.db", "what?.db", "100%.db", "a b.db", "x%20y.db", "q?mode=rwc.db", "#.db"]


@pytest.mark.parametrize("name", NAMES)
def test_uri_special_names_work_and_leave_no_stray_file(tmp_path, capsys, name):
    db = fake_db(tmp_path / name)
    if name == NAMES[0]:  # the report's figures take a second: one name is enough
        assert cli(capsys, "sweep-report", db, "--out", tmp_path / "rep")[0] == 0
    assert cli(capsys, "sweep-export", db, "--csv", tmp_path / "r.csv")[0] == 0
    assert len(read_runs(db)) == 3 and read_meta(db) is not None
    left = {p.name for p in tmp_path.iterdir()} - {"rep", "r.csv"}
    assert left <= {name, f"{name}-wal", f"{name}-shm"}, left


@pytest.mark.parametrize("name", NAMES[:3])
def test_a_sweep_resumes_a_database_of_a_special_name(tmp_path, capsys, name):
    spec = tmp_path / "s.toml"
    spec.write_text(TEXT)
    db = fake_db(tmp_path / name)
    code, out, _ = cli(capsys, "sweep", spec, "--out", db, "--no-progress")
    assert code == 0 and "0 to do, 3 already in" in out
    assert {p.name for p in tmp_path.iterdir()} <= {name, f"{name}-wal", f"{name}-shm", "s.toml"}


# ------------------------------------------------------------ damage, named
def _page_of(db: Path, table: str) -> int:
    con = sqlite3.connect(db)
    try:
        (root,) = con.execute(
            "SELECT rootpage FROM sqlite_master WHERE name = ?", (table,)
        ).fetchone()
        (size,) = con.execute("PRAGMA page_size").fetchone()
    finally:
        con.close()
    return (root - 1) * size


@pytest.mark.parametrize("table", ["runs", "meta"])
def test_a_damaged_table_names_the_path_and_the_table(tmp_path, capsys, table):
    db = fake_db(tmp_path / "r.db")
    offset = _page_of(db, table)
    with open(db, "r+b") as fh:
        fh.seek(offset)
        fh.write(b"\x0d\xff\xff\xff" + b"\xab" * 200)
    err = check(lambda: read_runs(db), SweepStoreError, str(db), f"'{table}'", "damaged")
    assert "malformed" in str(err) or "corrupt" in str(err) or "damaged" in str(err)
    code, _, stderr = cli(capsys, "sweep-export", db, "--csv", tmp_path / "r.csv")
    assert code == 2 and f"'{table}'" in stderr and str(db) in stderr


@pytest.mark.parametrize(
    ("content", "part"),
    [
        (b"not a database at all, just text\n" * 10, "not a SQLite database"),
        (b"SQLite format 3\x00" + b"\x00" * 84, "SQLite"),
        (b"\x00" * 4096, "not a SQLite database"),
    ],
    ids=["text", "header-only", "zeros"],
)
def test_a_file_that_is_not_a_database(tmp_path, content, part):
    db = tmp_path / "r.db"
    db.write_bytes(content)
    check(lambda: read_meta(db), SweepStoreError, str(db), part)


def test_a_truncated_database(tmp_path):
    db = fake_db(tmp_path / "r.db")
    data = db.read_bytes()
    db.write_bytes(data[: len(data) // 2])
    with pytest.raises(SweepStoreError) as info:
        read_runs(db)
    assert str(db) in str(info.value)


def test_another_sqlite_database(tmp_path, capsys):
    db = tmp_path / "other.db"
    con = sqlite3.connect(db)
    con.execute("CREATE TABLE customers (name)")
    con.commit()
    con.close()
    code, _, err = cli(capsys, "sweep-report", db, "--out", tmp_path / "rep")
    assert code == 2 and "not a flexjoint sweep database" in err and "customers" in err


# ------------------------------------------------------------ reports of failures
def test_a_report_where_every_run_failed(tmp_path, capsys):
    db = fake_db(tmp_path / "r.db", status="failed")
    code, _, err = cli(capsys, "sweep-report", db, "--out", tmp_path / "rep")
    assert code == 0, err
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "| iris-known | failed | 3 |" in text and "error: SimulationError: boom" in text
    assert "The 3 worst runs" in text and "max abs(q - q_d) = none rad" in text


def test_worst_zero_lists_none(tmp_path):
    db = fake_db(tmp_path / "r.db")
    paths = write_report(db, tmp_path / "rep", None, 0)
    assert "The 0 worst runs" in paths[-1].read_text() and "rerun:" not in paths[-1].read_text()


# ------------------------------------------------------------ full disk
def test_a_full_disk_keeps_every_committed_run(tmp_path):
    with small_filesystem(tmp_path / "full", "256k") as fs:
        db = fs / "r.db"
        spec = spec_from_text(
            TEXT.replace(
                "[0.1, 0.2, 0.3]",
                "[" + ", ".join(str(round(0.001 * i, 3)) for i in range(1, 400)) + "]",
            )
        )
        written = 0
        with SweepStore(db, spec.canonical(), spec.parameters) as store:
            with pytest.raises(SweepStoreError) as info:
                for r in spec.runs():
                    store.add(r.run_id, r.index, r.scenario, r.params, {"error": "x" * 2000})
                    written += 1
        assert str(db) in str(info.value) and "full" in str(info.value)
        assert 0 < written < spec.size()
        assert len(read_runs(db)) == written  # every committed run, none half-written
        con = sqlite3.connect(db)
        assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        con.close()


def test_a_report_onto_a_full_disk_keeps_the_old_report(tmp_path):
    db = fake_db(tmp_path / "r.db")
    with small_filesystem(tmp_path / "full", "64k") as fs:
        (fs / "report.md").write_text("the old report\n")
        (fs / "filler").write_bytes(b"\0" * (64 * 1024 - 4096 * 2))
        with pytest.raises(FileWriteError) as info:
            write_report(db, fs, None, 3)
        assert str(fs) in str(info.value)
        assert (fs / "report.md").read_text() == "the old report\n"
        assert not [p for p in fs.iterdir() if p.name.startswith(".")]  # no temporary files


# ------------------------------------------------------------ processes
WRITER = """
import sys, time
from flexjoint.sweeps import spec_from_text
from flexjoint.sweeps.store import SweepStore
spec = spec_from_text(open(sys.argv[1]).read())
runs = spec.runs()[int(sys.argv[3])::int(sys.argv[4])]
with SweepStore(sys.argv[2], spec.canonical(), spec.parameters) as store:
    for r in runs:
        store.add(r.run_id, r.index, r.scenario, r.params, {"status": "stable", "error": None})
        print(r.run_id, flush=True)
        time.sleep(float(sys.argv[5]))
"""


def _many(tmp_path: Path, count: int) -> Path:
    path = tmp_path / "many.toml"
    values = ", ".join(str(round(0.001 * i, 3)) for i in range(count))
    path.write_text(TEXT.replace("[0.1, 0.2, 0.3]", f"[{values}]"))
    return path


def _writer(spec: Path, db: Path, start: int, step: int, pause: float) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen(
        [sys.executable, "-c", WRITER, str(spec), str(db), str(start), str(step), str(pause)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_concurrent_writers_lose_and_duplicate_nothing(tmp_path):
    spec = _many(tmp_path, 60)
    db = tmp_path / "r.db"
    fake_db_spec = spec_from_text(spec.read_text())
    SweepStore(db, fake_db_spec.canonical(), fake_db_spec.parameters).close()
    procs = [_writer(spec, db, i, 2, 0.0) for i in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
    df = read_runs(db)
    assert len(df) == 60 and df["run_id"].is_unique


def test_kill_9_mid_write_keeps_every_committed_run(tmp_path):
    spec = _many(tmp_path, 200)
    db = tmp_path / "r.db"
    proc = _writer(spec, db, 0, 1, 0.01)
    committed = []
    assert proc.stdout is not None
    deadline = time.monotonic() + 60
    while len(committed) < 20 and time.monotonic() < deadline:
        committed.append(proc.stdout.readline().strip())
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(30)
    df = read_runs(db)
    assert set(committed) <= set(df["run_id"]) and df["run_id"].is_unique
    assert 20 <= len(df) < 200
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    con.close()
