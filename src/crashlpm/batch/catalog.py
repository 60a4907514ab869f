"""The batch catalog: one SQLite file, one row per task (spec section 8).

Tables
------
``fits``
    One row per fit: ``name``, ``status``, ``cost``, ``result_json`` (the
    fit file's content), ``config_json`` and ``config_hash`` (what was
    asked), ``model``, ``path``, ``error``, ``attempts``, ``queued_at``,
    ``started_at``, ``finished_at`` (UTC, ISO 8601), ``elapsed_s``,
    ``worker``, ``run_id``.
``predictions``
    The same columns (no ``cost``; ``kind`` is ``predict`` or ``study``,
    ``fit`` the fit it used) for predictions and chunks of studies.
``study_points``
    One row per point of a study: ``study``, ``idx``, ``task``,
    ``speed_kmh``, ``mass_kg``, the metric keys, ``model_crush_m``,
    ``diverged``, ``outside_range``, ``extrapolated``, ``warnings``.
``runs``
    One row per ``crashlpm batch`` run, with its counts.

Status is ``running`` from submission to result, then ``done`` or
``failed``; ``interrupted`` when a run was stopped first. Only the
coordinating process writes, and every change is one transaction, so a
killed batch leaves whole rows: the next run redoes what is not ``done``.
"""

from __future__ import annotations

import json
import sqlite3
import time
from collections.abc import Iterable, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..errors import FormatError
from ..metricspec import METRIC_KEYS, MK

__all__ = ["Catalog", "STATUSES", "SCHEMA_VERSION", "POINT_COLUMNS"]

SCHEMA_VERSION = 1
STATUSES = ("running", "done", "failed", "interrupted")
POINT_COLUMNS = (*METRIC_KEYS, MK.restitution, "model_crush_m")

_TASK_COLUMNS = """
    status TEXT NOT NULL CHECK (status IN ('running', 'done', 'failed', 'interrupted')),
    result_json TEXT,
    config_json TEXT NOT NULL,
    config_hash TEXT NOT NULL,
    error TEXT,
    attempts INTEGER NOT NULL DEFAULT 0,
    queued_at TEXT,
    started_at TEXT,
    finished_at TEXT,
    elapsed_s REAL,
    worker TEXT,
    run_id INTEGER"""

_SCHEMA = f"""
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS fits (
    name TEXT PRIMARY KEY,
    cost REAL,
    model TEXT,
    path TEXT,{_TASK_COLUMNS});
CREATE TABLE IF NOT EXISTS predictions (
    name TEXT PRIMARY KEY,
    kind TEXT NOT NULL,
    fit TEXT,
    study TEXT,{_TASK_COLUMNS});
CREATE TABLE IF NOT EXISTS study_points (
    study TEXT NOT NULL,
    idx INTEGER NOT NULL,
    task TEXT NOT NULL,
    speed_kmh REAL NOT NULL,
    mass_kg REAL NOT NULL,
    {", ".join(f"{c} REAL" for c in POINT_COLUMNS)},
    diverged INTEGER,
    outside_range INTEGER,
    extrapolated INTEGER,
    warnings TEXT,
    PRIMARY KEY (study, idx));
CREATE TABLE IF NOT EXISTS runs (
    run_id INTEGER PRIMARY KEY AUTOINCREMENT,
    manifest TEXT,
    started_at TEXT,
    finished_at TEXT,
    status TEXT,
    workers TEXT,
    n_tasks INTEGER,
    n_skipped INTEGER,
    n_done INTEGER,
    n_failed INTEGER,
    crashlpm_version TEXT);
"""


def _iso(t: float | None) -> str | None:
    if t is None:
        return None
    return datetime.fromtimestamp(t, tz=UTC).isoformat(timespec="milliseconds")


class Catalog:
    """An open catalog (created with its tables when missing).

    Parameters
    ----------
    path : str or PathLike
    create : bool
        Create the file when it does not exist (``crashlpm batch``); else
        a missing file is an error (``crashlpm catalog``).
    """

    def __init__(self, path, *, create: bool = True) -> None:
        self.path = Path(path)
        exists = self.path.is_file() and self.path.stat().st_size > 0
        if not create and not exists:
            raise FormatError("no such catalog file", path=self.path)
        if create:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        need = {"fits", "predictions", "study_points", "runs", "meta"}
        try:
            self.db = sqlite3.connect(self.path, timeout=30.0)
            self.db.row_factory = sqlite3.Row
            tables = {r[0] for r in self.db.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table'")}
            if exists and not need <= tables:
                self.db.close()
                raise FormatError("not a crashlpm catalog (it has no fits table)",
                                  path=self.path)
            if create:  # checked first: a file that is not ours is never changed
                self.db.execute("PRAGMA journal_mode=WAL")
                with self.db:
                    self.db.executescript(_SCHEMA)
                    self.db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)",
                                    (str(SCHEMA_VERSION),))
        except sqlite3.DatabaseError as exc:
            raise FormatError(f"not a crashlpm catalog (SQLite: {exc})", path=self.path) from None

    def close(self) -> None:
        self.db.close()

    def __enter__(self) -> Catalog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------ planning
    def existing(self, table: str) -> dict[str, sqlite3.Row]:
        """name -> (status, config_hash) of every row of ``table``."""
        rows = self.db.execute(f"SELECT name, status, config_hash FROM {table}")
        return {r["name"]: r for r in rows}

    def fit_file(self, name: str) -> dict[str, Any]:
        """The fit file's content of the fit ``name`` (a done row of ``fits``).

        Raises
        ------
        InputError
            naming the catalog: no such fit (with the names there are), or a
            fit that is not done (its status, and its error where it failed).
        """
        from ..errors import InputError

        row = self.db.execute("SELECT status, result_json, error FROM fits WHERE name = ?",
                              (name,)).fetchone()
        if row is None:
            names = [r[0] for r in self.db.execute("SELECT name FROM fits ORDER BY name")]
            shown = ", ".join(names[:20]) + (", ..." if len(names) > 20 else "")
            raise InputError(f"{self.path}: no fit {name!r} (fits: {shown or 'none'})")
        if row["status"] != "done" or row["result_json"] is None:
            why = f": {row['error']}" if row["error"] else ""
            raise InputError(f"{self.path}: fit {name!r} is {row['status']}, it has no fit "
                             f"file{why}")
        try:
            return json.loads(row["result_json"])
        except ValueError as exc:
            raise FormatError(f"fit {name!r}: its fit file in the catalog is not JSON "
                              f"({exc})", path=self.path) from None

    def result(self, table: str, name: str) -> dict | None:
        row = self.db.execute(f"SELECT result_json FROM {table} WHERE name = ?",
                              (name,)).fetchone()
        return None if row is None or row[0] is None else json.loads(row[0])

    # ------------------------------------------------------------ writing
    def begin_run(self, manifest: str, workers: str, n_tasks: int, n_skipped: int) -> int:
        from .. import __version__

        with self.db:
            cur = self.db.execute(
                "INSERT INTO runs (manifest, started_at, status, workers, n_tasks, n_skipped, "
                "n_done, n_failed, crashlpm_version) VALUES (?, ?, 'running', ?, ?, ?, 0, 0, ?)",
                (manifest, _iso(time.time()), workers, n_tasks, n_skipped, __version__))
        return int(cur.lastrowid)

    def finish_run(self, run_id: int, status: str, n_done: int, n_failed: int) -> None:
        with self.db:
            self.db.execute("UPDATE runs SET finished_at = ?, status = ?, n_done = ?, "
                            "n_failed = ? WHERE run_id = ?",
                            (_iso(time.time()), status, n_done, n_failed, run_id))

    def queue(self, tasks: Sequence, run_id: int) -> None:
        """Mark ``tasks`` running (one transaction): old results are cleared."""
        now = _iso(time.time())
        with self.db:
            for t in tasks:
                cfg = json.dumps(t.config, sort_keys=True)
                if t.table == "fits":
                    self.db.execute(
                        "INSERT INTO fits (name, status, config_json, config_hash, model, path, "
                        "attempts, queued_at, run_id) VALUES (?, 'running', ?, ?, ?, ?, 1, ?, ?) "
                        "ON CONFLICT(name) DO UPDATE SET status = 'running', config_json = "
                        "excluded.config_json, config_hash = excluded.config_hash, model = "
                        "excluded.model, path = excluded.path, attempts = attempts + 1, "
                        "queued_at = excluded.queued_at, run_id = excluded.run_id, "
                        "result_json = NULL, cost = NULL, error = NULL, started_at = NULL, "
                        "finished_at = NULL, elapsed_s = NULL, worker = NULL",
                        (t.name, cfg, t.config_hash, t.config.get("model", "kelvin-piecewise"),
                         _path_text(t.config.get("path")), now, run_id))
                else:
                    self.db.execute(
                        "INSERT INTO predictions (name, kind, fit, study, status, config_json, "
                        "config_hash, attempts, queued_at, run_id) VALUES "
                        "(?, ?, ?, ?, 'running', ?, ?, 1, ?, ?) ON CONFLICT(name) DO UPDATE SET "
                        "status = 'running', kind = excluded.kind, fit = excluded.fit, "
                        "study = excluded.study, config_json = excluded.config_json, "
                        "config_hash = excluded.config_hash, attempts = attempts + 1, "
                        "queued_at = excluded.queued_at, run_id = excluded.run_id, "
                        "result_json = NULL, error = NULL, started_at = NULL, "
                        "finished_at = NULL, elapsed_s = NULL, worker = NULL",
                        (t.name, t.kind, t.fit, t.study, cfg, t.config_hash, now, run_id))
                    if t.kind == "study":
                        self.db.execute("DELETE FROM study_points WHERE task = ?", (t.name,))

    def prune_study(self, study: str, keep: Sequence[str]) -> int:
        """Delete a study's chunks (and points) that its manifest no longer has."""
        keep = set(keep)
        old = [r[0] for r in self.db.execute(
            "SELECT name FROM predictions WHERE kind = 'study' AND study = ?", (study,))]
        gone = [n for n in old if n not in keep]
        with self.db:
            for n in gone:
                self.db.execute("DELETE FROM study_points WHERE task = ?", (n,))
                self.db.execute("DELETE FROM predictions WHERE name = ?", (n,))
        return len(gone)

    def record(self, task, outcome: dict[str, Any]) -> str:
        """Write a task's outcome (one transaction); returns its status."""
        status = "done" if outcome.get("ok") else "failed"
        result = outcome.get("result")
        values = (status, None if result is None else json.dumps(result),
                  outcome.get("error"), _iso(outcome.get("started_at")),
                  _iso(outcome.get("finished_at")), outcome.get("elapsed_s"),
                  outcome.get("worker"), task.name)
        with self.db:
            if task.table == "fits":
                cost = None if result is None else result.get("cost")
                self.db.execute(
                    "UPDATE fits SET status = ?, result_json = ?, error = ?, started_at = ?, "
                    "finished_at = ?, elapsed_s = ?, worker = ?, cost = ? WHERE name = ?",
                    values[:-1] + (cost, task.name))
            else:
                self.db.execute(
                    "UPDATE predictions SET status = ?, result_json = ?, error = ?, "
                    "started_at = ?, finished_at = ?, elapsed_s = ?, worker = ? "
                    "WHERE name = ?", values)
                if task.kind == "study" and result is not None:
                    self._points(task, result["rows"])
        return status

    def _points(self, task, rows: Iterable[dict]) -> None:
        cols = ("study", "idx", "task", "speed_kmh", "mass_kg", *POINT_COLUMNS, "diverged",
                "outside_range", "extrapolated", "warnings")
        sql = (f"INSERT OR REPLACE INTO study_points ({', '.join(cols)}) VALUES "
               f"({', '.join('?' * len(cols))})")
        for r in rows:
            flags = r.get("flags", {})
            self.db.execute(sql, (
                task.study, r["index"], task.name, r["speed_kmh"], r["mass_kg"],
                *(r.get(c) for c in POINT_COLUMNS), int(bool(flags.get("diverged"))),
                int(bool(flags.get("outside_range"))), int(bool(flags.get("extrapolated"))),
                json.dumps(r.get("warnings", []))))

    def interrupt(self, names_by_table: dict[str, list[str]]) -> None:
        """Mark unfinished tasks ``interrupted`` (one transaction)."""
        with self.db:
            for table, names in names_by_table.items():
                self.db.executemany(
                    f"UPDATE {table} SET status = 'interrupted' WHERE name = ? "
                    "AND status = 'running'", [(n,) for n in names])

    # ------------------------------------------------------------ reading
    def rows(self, table: str, *, status: str | None = None,
             name: str | None = None) -> list[dict[str, Any]]:
        """Rows of ``fits``, ``predictions``, ``study_points`` or ``runs`` as dicts
        (``name`` is a glob pattern; ``status`` one of :data:`STATUSES`)."""
        if table not in ("fits", "predictions", "study_points", "runs"):
            raise ValueError(f"unknown table {table!r}")
        where, args = [], []
        if status is not None:
            where.append("status = ?")
            args.append(status)
        if name is not None:
            key = "study" if table == "study_points" else "name"
            where.append(f"{key} GLOB ?")
            args.append(name)
        order = {"study_points": "study, idx", "runs": "run_id"}.get(table, "name")
        sql = f"SELECT * FROM {table}" + (f" WHERE {' AND '.join(where)}" if where else "")
        return [dict(r) for r in self.db.execute(sql + f" ORDER BY {order}", args)]

    def study_rows(self, study: str) -> list[dict[str, Any]]:
        """The points of ``study``, in order."""
        return self.rows("study_points", name=study)

    def studies(self) -> list[str]:
        """Names of the studies with chunks in the catalog."""
        return [r[0] for r in self.db.execute(
            "SELECT DISTINCT study FROM predictions WHERE kind = 'study' ORDER BY study")]

    def study_chunks(self, study: str) -> list[dict[str, Any]]:
        """``name``, ``status`` and ``result_json`` of each chunk of ``study``."""
        return [dict(r) for r in self.db.execute(
            "SELECT name, status, result_json FROM predictions WHERE kind = 'study' AND "
            "study = ? ORDER BY name", (study,))]


def _path_text(path):
    """The ``path`` column: a fit of several tests lists them, separated by ``; ``."""
    return "; ".join(map(str, path)) if isinstance(path, list) else path
