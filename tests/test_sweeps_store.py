"""The sweep database: real SQLite files; foreign, changed and unwritable ones refused."""

from __future__ import annotations

import json
import os
import sqlite3

import pytest

from flexjoint.sweeps.errors import SweepStoreError
from flexjoint.sweeps.store import SweepStore, check_spec, read_meta, read_runs

TEXT = json.dumps({"spec": 1})
RESULT = {"status": "stable", "max_tracking_error": 1e-6, "wall_s": 0.5, "error": None}


def _store(path, spec=TEXT, fresh=False):
    return SweepStore(path, spec, ("model.size", "option.order"), fresh)


def test_rows_once_each_and_meta(tmp_path) -> None:
    db = tmp_path / "r.db"
    with _store(db) as s:
        assert s.done() == set()
        assert s.add("a1", 0, "iris-known", {"model.size": 0.1, "option.order": 5}, RESULT)
        assert not s.add("a1", 0, "iris-known", {"model.size": 0.1, "option.order": 5}, RESULT)
        assert s.add("b2", 1, "iris-known", {"model.size": 0.2, "option.order": 9}, RESULT)
        assert s.done() == {"a1", "b2"}
    with _store(db) as s:  # reopened with the same spec: the rows are kept
        assert s.done() == {"a1", "b2"}
    con = sqlite3.connect(db)
    rows = con.execute(
        'SELECT run_id, "model.size", "option.order", status, params FROM runs'
    ).fetchall()
    assert sorted(rows) == [
        ("a1", 0.1, 5, "stable", '{"model.size": 0.1, "option.order": 5}'),
        ("b2", 0.2, 9, "stable", '{"model.size": 0.2, "option.order": 9}'),
    ]
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    con.close()
    meta = read_meta(db)
    assert meta["format"] == "flexjoint-sweep" and meta["spec"] == TEXT
    df = read_runs(db)
    assert list(df["run_id"]) == ["a1", "b2"]
    assert df["max_tracking_error"].tolist() == [1e-6, 1e-6]


def test_changed_spec_refused_unless_fresh(tmp_path) -> None:
    db = tmp_path / "r.db"
    with _store(db) as s:
        s.add("a1", 0, "iris-known", {}, RESULT)
    other = json.dumps({"spec": 2})
    with pytest.raises(SweepStoreError, match="holds a sweep of another spec.*--fresh"):
        _store(db, other)
    assert read_meta(db)["spec"] == TEXT  # untouched
    with _store(db, other, fresh=True) as s:
        assert s.done() == set()
    assert read_meta(db)["spec"] == other
    with _store(db, other, fresh=True) as s:  # fresh on the same spec: starts again too
        s.add("c3", 0, "iris-known", {}, RESULT)
    with _store(db, other, fresh=True) as s:
        assert s.done() == set()


def test_foreign_databases_refused(tmp_path) -> None:
    foreign = tmp_path / "other.db"
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE people (name TEXT)")
    con.commit()
    con.close()
    with pytest.raises(SweepStoreError, match="SQLite database but not a flexjoint sweep database"):
        _store(foreign)
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE meta (key TEXT, value TEXT)")
    con.execute("CREATE TABLE runs (x)")
    con.execute("INSERT INTO meta VALUES ('format', 'something-else')")
    con.commit()
    con.close()
    with pytest.raises(SweepStoreError, match="meta format 'something-else'"):
        _store(foreign)
    text = tmp_path / "notes.db"
    text.write_text("these are my notes, not a database\n" * 100)
    with pytest.raises(SweepStoreError, match="is not a SQLite database"):
        _store(text)
    with pytest.raises(SweepStoreError, match="is not a SQLite database"):
        _store(text, fresh=True)  # --fresh never overwrites someone else's file
    assert text.read_text().startswith("these are my notes")


def test_unwritable(tmp_path) -> None:
    plain = tmp_path / "plain"
    plain.write_text("a file, not a folder")
    with pytest.raises(SweepStoreError, match="folder .* does not exist or is not writable"):
        check_spec(plain / "r.db", TEXT)
    if os.geteuid() != 0:  # root writes into read-only folders and files
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        try:
            with pytest.raises(SweepStoreError, match="does not exist or is not writable"):
                check_spec(ro / "r.db", TEXT)
        finally:
            ro.chmod(0o755)
        db = tmp_path / "r.db"
        _store(db).close()
        db.chmod(0o444)
        with pytest.raises(SweepStoreError, match="is not writable"):
            _store(db)


def test_missing_folder_and_directory(tmp_path) -> None:
    with pytest.raises(SweepStoreError, match="does not exist or is not writable"):
        check_spec(tmp_path / "no" / "such" / "r.db", TEXT)
    with pytest.raises(SweepStoreError, match="is a directory"):
        check_spec(tmp_path, TEXT)
    with pytest.raises(SweepStoreError, match="missing or empty"):
        read_runs(tmp_path / "none.db")


def test_add_many_in_one_transaction_and_an_older_database_gains_the_new_columns(
    tmp_path,
) -> None:
    db = tmp_path / "r.db"
    with _store(db) as s:
        pass
    con = sqlite3.connect(db)
    con.execute("ALTER TABLE runs DROP COLUMN sim_s")  # as flexjoint wrote it before sim_s
    con.commit()
    con.close()
    timed = {**RESULT, "sim_s": 0.4}
    with _store(db) as s:
        rows = [("a1", 0, "iris-known", {"model.size": 0.1}, timed)] * 2
        rows.append(("b2", 1, "iris-known", {"model.size": 0.2}, timed))
        assert s.add_many(rows) == 2  # a1 twice: kept once
        s.set_meta("last_sweep", '{"runs": 2}')
    df = read_runs(db)
    assert df["sim_s"].tolist() == [0.4, 0.4]
    assert read_meta(db)["last_sweep"] == '{"runs": 2}'
