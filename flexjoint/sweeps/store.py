"""The results of a sweep in SQLite (the standard library's ``sqlite3``).

Two tables:

``meta`` (``key``, ``value``)
    ``format`` = ``"flexjoint-sweep"``, ``format_version``, ``spec`` (the spec's
    canonical JSON, :meth:`~flexjoint.sweeps.spec.SweepSpec.canonical`),
    ``created``, ``flexjoint`` (the version that created it).
``runs``
    one row per finished run: ``run_id`` (primary key), ``run_index``,
    ``scenario``, one column per parameter (named as in the spec, e.g.
    ``"model.size"``), the metrics of :data:`METRIC_COLUMNS`, and ``params``
    (the parameters as JSON).

Each finished run is one transaction (``INSERT``; WAL journal, ``synchronous =
NORMAL``), so a sweep killed at any moment keeps every run it finished and none
twice: the primary key refuses a second row for a ``run_id``. (An operating
system crash or power cut may lose the last few runs, which a restart then runs
again; it does not corrupt the file.)
"""

from __future__ import annotations

import contextlib
import json
import os
import sqlite3
import time
import urllib.parse
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from flexjoint._version import __version__
from flexjoint.sweeps.errors import SweepStoreError

FORMAT = "flexjoint-sweep"
FORMAT_VERSION = "1"
#: The metric columns of ``runs`` and their SQLite types.
METRIC_COLUMNS: dict[str, str] = {
    "status": "TEXT",
    "reason": "TEXT",
    "max_tracking_error": "REAL",
    "max_force_error": "REAL",
    "max_input": "REAL",
    "max_drift": "REAL",
    "max_input_step": "REAL",
    "t_end": "REAL",
    "wall_s": "REAL",
    "sim_s": "REAL",
    "error": "TEXT",
    "worker": "TEXT",
    "finished": "TEXT",
}


def _quote(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


def _connect(path: Path) -> sqlite3.Connection:
    try:
        con = sqlite3.connect(path, timeout=30.0, isolation_level=None)
    except sqlite3.Error as exc:
        raise SweepStoreError(
            f"cannot open the sweep database {str(path)!r}: {exc}; give a writable file path"
        ) from None
    return con


def connect_readonly(path: str | Path) -> sqlite3.Connection:
    """A read-only connection to the database ``path`` (an escaped ``file:`` URI).

    Any file name works (``#``, ``?``, ``%`` are escaped, so nothing else is opened
    or created). In a read-only folder a WAL database without its ``-shm`` file
    cannot be opened read-only; it is then opened ``immutable`` when it has no
    pending WAL content (else refused: copy it to a writable folder).

    Raises
    ------
    SweepStoreError
        It cannot be opened, naming the path and whether its folder is read-only.
    """
    p = Path(path).resolve()
    uri = f"file:{urllib.parse.quote(str(p), safe='/')}?mode=ro"
    folder_ro = not os.access(p.parent, os.W_OK)
    wal = Path(f"{p}-wal")
    try:
        con = sqlite3.connect(uri, uri=True, timeout=30.0)
        con.execute("SELECT 1 FROM sqlite_master LIMIT 1").fetchall()
        return con
    except sqlite3.OperationalError as exc:
        con.close()
        if not folder_ro:
            raise SweepStoreError(f"cannot read the sweep database {str(p)!r}: {exc}") from None
        if wal.exists() and wal.stat().st_size > 0:
            raise SweepStoreError(
                f"cannot read the sweep database {str(p)!r}: its folder {str(p.parent)!r} is "
                f"read-only and it has pending WAL content ({str(wal)!r}) SQLite cannot read "
                "there; copy the database and its -wal file to a writable folder"
            ) from None
    except sqlite3.DatabaseError as exc:
        con.close()
        raise SweepStoreError(
            f"{str(p)!r} is not a SQLite database ({exc}); give another file or remove it"
        ) from None
    try:  # a read-only folder, nothing pending: no one can be writing it
        con = sqlite3.connect(f"{uri}&immutable=1", uri=True, timeout=30.0)
        con.execute("SELECT 1 FROM sqlite_master LIMIT 1").fetchall()
    except sqlite3.DatabaseError as exc:
        con.close()
        raise SweepStoreError(
            f"cannot read the sweep database {str(p)!r} (its folder is read-only): {exc}"
        ) from None
    return con


def read_meta(path: str | Path) -> dict[str, str] | None:
    """The ``meta`` table of an existing sweep database; None if ``path`` has no tables.

    Raises
    ------
    SweepStoreError
        ``path`` is not SQLite, or a SQLite file that is not a flexjoint sweep database.
    """
    p = Path(path)
    if p.is_dir():
        raise SweepStoreError(f"the sweep database {str(p)!r} is a directory; give a file name")
    if not p.exists() or p.stat().st_size == 0:
        return None
    con = connect_readonly(p)
    try:
        try:
            rows = con.execute("SELECT name FROM sqlite_master WHERE type='table'").fetchall()
        except sqlite3.DatabaseError as exc:
            raise SweepStoreError(
                f"{str(p)!r} is not a SQLite database ({exc}); give another --out or remove it"
            ) from None
        tables = {r[0] for r in rows}
        if not tables:
            return None
        if "meta" not in tables or "runs" not in tables:
            raise SweepStoreError(
                f"{str(p)!r} is a SQLite database but not a flexjoint sweep database (tables "
                f"{sorted(tables)}); give another --out or remove it"
            )
        try:
            meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
        except (sqlite3.DatabaseError, ValueError, TypeError) as exc:
            raise SweepStoreError(damaged(p, "meta", exc)) from None
    finally:
        con.close()
    if meta.get("format") != FORMAT:
        raise SweepStoreError(
            f"{str(p)!r} is a SQLite database but not a flexjoint sweep database (meta format "
            f"{meta.get('format')!r}); give another --out or remove it"
        )
    if meta.get("format_version") != FORMAT_VERSION:
        raise SweepStoreError(
            f"{str(p)!r} is a flexjoint sweep database of format version "
            f"{meta.get('format_version')!r}; this flexjoint reads version {FORMAT_VERSION}"
        )
    return meta


def check_spec(path: str | Path, spec_json: str, fresh: bool = False) -> dict[str, str] | None:
    """Check, without writing, that ``path`` can hold a sweep of ``spec_json``.

    Returns its meta (None for a new database). A database of another spec is
    refused unless ``fresh`` (then :class:`SweepStore` empties it).
    """
    p = Path(path)
    meta = read_meta(p)
    folder = p.parent if str(p.parent) else Path(".")
    if p.exists() and not os.access(p, os.W_OK):
        raise SweepStoreError(
            f"the sweep database {str(p)!r} is read-only; a sweep writes its runs there (give "
            "another --out; sweep-report and sweep-export only read it)"
        )
    if p.exists() and not os.access(folder, os.W_OK):
        raise SweepStoreError(
            f"the sweep database {str(p)!r} is in a read-only folder {str(folder)!r}; a sweep "
            "writes its journal beside it (give another --out; sweep-report and sweep-export "
            "only read it)"
        )
    if not p.exists() and not (folder.is_dir() and os.access(folder, os.W_OK)):
        raise SweepStoreError(
            f"cannot create the sweep database {str(p)!r}: its folder {str(folder)!r} does not "
            "exist or is not writable"
        )
    if meta is not None and meta.get("spec") != spec_json and not fresh:
        raise SweepStoreError(
            f"{str(p)!r} holds a sweep of another spec (stored: {meta.get('spec')}); pass "
            "--fresh (fresh=True) to discard its runs and start again, or give another --out"
        )
    return meta


class SweepStore:
    """An open sweep database (see the module docstring); use it as a context manager.

    Parameters
    ----------
    path
        The SQLite file (created if missing).
    spec_json
        The spec's canonical JSON.
    parameters
        The parameter names (one column each).
    fresh
        Drop the database's runs (of this spec or another; without it a database of
        another spec is refused).
    """

    def __init__(
        self, path: str | Path, spec_json: str, parameters: Sequence[str], fresh: bool = False
    ):
        self.path = Path(path)
        meta = check_spec(self.path, spec_json, fresh)
        self.parameters = tuple(parameters)
        self._con = _connect(self.path)
        try:
            self._con.execute("PRAGMA journal_mode=WAL")
            # WAL + NORMAL: a committed run survives the process being killed (kill -9);
            # an OS crash or power cut may lose the last runs, never corrupt the file
            self._con.execute("PRAGMA synchronous=NORMAL")
            with self._transaction():
                if meta is not None and fresh:
                    self._con.execute("DROP TABLE IF EXISTS runs")
                    self._con.execute("DELETE FROM meta")
                    meta = None
                self._create(spec_json, meta is None)
        except sqlite3.Error as exc:
            self._con.close()
            raise SweepStoreError(
                f"cannot write the sweep database {str(self.path)!r}: {exc}"
            ) from None

    @contextlib.contextmanager
    def _transaction(self) -> Iterator[None]:
        self._con.execute("BEGIN IMMEDIATE")
        try:
            yield
        except BaseException:
            self._con.execute("ROLLBACK")
            raise
        self._con.execute("COMMIT")

    def _create(self, spec_json: str, new: bool) -> None:
        columns = ", ".join(
            ["run_id TEXT PRIMARY KEY", "run_index INTEGER", "scenario TEXT"]
            + [_quote(p) for p in self.parameters]
            + [f"{k} {t}" for k, t in METRIC_COLUMNS.items()]
            + ["params TEXT"]
        )
        self._con.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
        self._con.execute(f"CREATE TABLE IF NOT EXISTS runs ({columns})")
        have = {r[1] for r in self._con.execute("PRAGMA table_info(runs)")}
        for name, kind in METRIC_COLUMNS.items():  # a database of an older flexjoint
            if name not in have:
                self._con.execute(f"ALTER TABLE runs ADD COLUMN {name} {kind}")
        if new:
            rows = {
                "format": FORMAT,
                "format_version": FORMAT_VERSION,
                "spec": spec_json,
                "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "flexjoint": __version__,
            }
            self._con.executemany("INSERT INTO meta VALUES (?, ?)", rows.items())

    def done(self) -> set[str]:
        """The ``run_id`` of every run in the database."""
        return {r[0] for r in self._con.execute("SELECT run_id FROM runs")}

    def add(
        self,
        run_id: str,
        index: int,
        scenario: str,
        params: Mapping[str, Any],
        result: Mapping[str, Any],
    ) -> bool:
        """Write one finished run (one transaction); False if it was already there."""
        return self.add_many([(run_id, index, scenario, params, result)]) == 1

    def add_many(self, rows: Sequence[tuple[str, int, str, Mapping[str, Any], Mapping]]) -> int:
        """Write finished runs ``(run_id, index, scenario, params, result)`` in one transaction.

        Returns how many were new (a run already there is kept as it was).
        """
        items = [self._values(*row) for row in rows]
        added = 0
        try:
            with self._transaction():
                for values in items:
                    names = ", ".join(_quote(k) for k in values)
                    marks = ", ".join("?" for _ in values)
                    cur = self._con.execute(
                        f"INSERT OR IGNORE INTO runs ({names}) VALUES ({marks})",
                        list(values.values()),
                    )
                    added += cur.rowcount
        except sqlite3.Error as exc:
            ids = ", ".join(str(row[0]) for row in rows[:3]) + (" ..." if len(rows) > 3 else "")
            raise SweepStoreError(f"cannot write runs {ids} to {str(self.path)!r}: {exc}") from None
        return added

    def set_meta(self, key: str, value: str) -> None:
        """Set ``key`` of the database's ``meta`` table (one transaction)."""
        try:
            with self._transaction():
                self._con.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, value))
        except sqlite3.Error as exc:
            raise SweepStoreError(f"cannot write {key!r} to {str(self.path)!r}: {exc}") from None

    def _values(
        self,
        run_id: str,
        index: int,
        scenario: str,
        params: Mapping[str, Any],
        result: Mapping[str, Any],
    ) -> dict[str, Any]:
        values: dict[str, Any] = {"run_id": run_id, "run_index": index, "scenario": scenario}
        values.update({p: params.get(p) for p in self.parameters})
        values.update({k: result.get(k) for k in METRIC_COLUMNS})
        values["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        values["params"] = json.dumps(dict(params), sort_keys=True)
        return values

    def close(self) -> None:
        """Close the connection."""
        self._con.close()

    def __enter__(self) -> SweepStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_runs(path: str | Path) -> Any:
    """The ``runs`` table as a pandas DataFrame (ordered by ``run_index``)."""
    import pandas as pd

    p = Path(path)
    if read_meta(p) is None:
        raise SweepStoreError(f"{str(p)!r} is not a sweep database (missing or empty)")
    con = connect_readonly(p)
    try:
        return pd.read_sql_query("SELECT * FROM runs ORDER BY run_index", con)
    except (sqlite3.DatabaseError, pd.errors.DatabaseError) as exc:
        raise SweepStoreError(damaged(p, "runs", exc)) from None
    finally:
        con.close()


def damaged(path: Path, table: str, exc: BaseException) -> str:
    """The message of a damaged table ``table`` of the database ``path``."""
    cause = " ".join(str(exc).split()).split(": ")[-1]
    return (
        f"the sweep database {str(path)!r} is damaged: its table {table!r} cannot be read "
        f"({cause}); restore it from a copy, or run the sweep again into a new --out"
    )


__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "METRIC_COLUMNS",
    "SweepStore",
    "check_spec",
    "connect_readonly",
    "damaged",
    "read_meta",
    "read_runs",
]
