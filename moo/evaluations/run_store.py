"""Run folder: configuration, every evaluation as it completes, Pareto set, figures.

Layout of a run folder ``RUN/``::

    scenario.toml        copy of the scenario file the run was started with
    settings.json        the run settings (method, budgets, seed, design box, ...)
    evaluations.sqlite   one row per finished evaluation, committed as it completes
    pareto.csv           the non-dominated feasible evaluations (rewritten at the end)
    *.png                figures

Each evaluation is keyed by a deterministic id (``"g0003-i0007"``: generation 3, index 7
of the population the GA asked for; ``"eps-0004"`` for a sweep point).  With a fixed seed
the GA regenerates the same populations on ``--resume``, so finished keys are read back
instead of re-evaluated; the design hash stored with each row detects a run whose
settings changed in between.  SQLite runs in WAL mode and commits every row, so a killed
process loses at most the evaluations that were still running.

A folder is checked, without writing anything, before it is opened (:meth:`RunStore.check`:
a JSON ``settings.json``, an SQLite file with the run tables) or a new run starts in it
(:meth:`RunStore.check_new`: no run, no other run's files), so a foreign or corrupted
folder is refused in one line (:class:`StoreError`) and left as it was.  A report opens
a run read-only (:meth:`RunStore.open` ``read_only``): it writes nothing, so the run's
wall time does not grow by the time spent reading it.

:class:`RunStore` is the runtime's store (:class:`moo.runtime.Store`) of the
multiobjective study; nothing outside it touches its database connection.
"""

from __future__ import annotations

import csv
import hashlib
import json
import sqlite3
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from moo.metrics.fronts import pareto_mask

__all__ = ["EvalRecord", "RunStore", "design_hash", "StoreError", "FOREIGN_FILES"]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS evaluations (
    key TEXT PRIMARY KEY,
    generation INTEGER NOT NULL,
    idx INTEGER NOT NULL,
    design_hash TEXT NOT NULL,
    x TEXT NOT NULL,
    J REAL,
    acc_max REAL,
    status TEXT NOT NULL,
    success INTEGER NOT NULL,
    iterations INTEGER NOT NULL,
    time_s REAL NOT NULL,
    wall_at REAL NOT NULL,
    warm_key TEXT,
    extra TEXT NOT NULL,
    warm BLOB
);
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
"""


class StoreError(ValueError):
    """A run folder is missing, incomplete, or inconsistent with the settings."""


#: Files of other kinds of run folders (``solve``, ``simulate``, ``compare``) that a new
#: multiobjective run would overwrite or be confused with.
FOREIGN_FILES = (
    "settings.json",
    "scenario.toml",
    "summary.json",
    "solution.csv",
    "comparison.json",
)

#: Columns of the ``evaluations`` table, in order.
_COLUMNS = (
    "key",
    "generation",
    "idx",
    "design_hash",
    "x",
    "J",
    "acc_max",
    "status",
    "success",
    "iterations",
    "time_s",
    "wall_at",
    "warm_key",
    "extra",
    "warm",
)


def _why(exc: BaseException) -> str:
    """The one-line reason of a reading error."""
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _check_database(path: Path) -> None:
    """Raise :class:`StoreError` unless ``path`` is an SQLite file (its header is read).

    No connection of its own: the tables are checked by the connection that opens the
    store (:func:`_check_tables`).  Extra short-lived connections to a run that another
    process is writing made a concurrent reader see "database disk image is malformed"
    now and then (``tests/moo/studies/test_resume.py``)."""
    if not path.is_file():
        raise StoreError(f"{path}: not a run database (not a file)")
    with path.open("rb") as fh:
        header = fh.read(16)
    if header != b"SQLite format 3\x00":
        raise StoreError(f"{path}: not a run database (not an SQLite file)")


def _check_tables(con: sqlite3.Connection, path: Path) -> None:
    """Raise :class:`StoreError` unless the database of ``con`` has the run tables (only
    read: a foreign database is left as it was)."""
    try:
        cols = [r[1] for r in con.execute("PRAGMA table_info(evaluations)").fetchall()]
        meta = con.execute("PRAGMA table_info(meta)").fetchall()
    except sqlite3.Error as exc:
        raise StoreError(f"{path}: not a run database ({_why(exc)})") from None
    if tuple(cols) != _COLUMNS or not meta:
        raise StoreError(f"{path}: not a run database (no evaluations and meta tables)")


def design_hash(x: np.ndarray) -> str:
    """Hex digest of the exact float64 bytes of a design vector."""
    return hashlib.sha1(np.ascontiguousarray(x, dtype=np.float64).tobytes()).hexdigest()[:16]


@dataclass(frozen=True)
class EvalRecord:
    """One finished evaluation.

    Attributes
    ----------
    key
        Deterministic id (``"g0003-i0007"``, ``"eps-0004"``, ...).
    generation, index
        Generation (or round, or sweep position) and index within it.
    x
        Design vector in SI units (radians), shape (n_var,).
    J, acc_max
        Objectives (NaN when the evaluation failed before producing them), -, m/s^2.
    status
        Solver or simulation status (IPOPT's return status for the OCP).
    success
        Whether the evaluation counts as feasible.
    iterations
        IPOPT iterations (0 for simulations).
    time_s
        Wall time of the evaluation itself, s.
    wall_at
        Run wall time (accumulated over resumes) when it finished, s.
    warm_key
        Key of the evaluation it was warm-started from (``None``: cold start).
    extra
        Further JSON-friendly facts (worker pid, minimum altitude, ...).
    warm
        Primal/dual vectors for warm starts (concatenated float64), or ``None``.
    """

    key: str
    generation: int
    index: int
    x: np.ndarray
    J: float
    acc_max: float
    status: str
    success: bool
    iterations: int = 0
    time_s: float = 0.0
    wall_at: float = 0.0
    warm_key: str | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)
    warm: bytes | None = None

    @property
    def ok(self) -> bool:
        """Whether the evaluation counts as feasible (the runtime's record protocol)."""
        return self.success

    @property
    def objectives(self) -> np.ndarray:
        """``[J, acc_max]``."""
        return np.array([self.J, self.acc_max], dtype=float)


class RunStore:
    """A run folder with its SQLite database of evaluations.

    Use :meth:`create` for a new run and :meth:`open` for an existing one (``read_only``
    for a report: no writes, and closing saves no wall time).
    """

    def __init__(self, folder: Path, read_only: bool = False) -> None:
        self.folder = Path(folder)
        self.db_path = self.folder / "evaluations.sqlite"
        self.read_only = bool(read_only)
        existed = self.db_path.exists()
        self._con = sqlite3.connect(self.db_path, timeout=30.0)
        if existed:  # a run database, checked before anything is written to it
            try:
                _check_tables(self._con, self.db_path)
            except StoreError:
                self._con.close()
                raise
        if not self.read_only:
            self._con.execute("PRAGMA journal_mode=WAL")
            self._con.execute("PRAGMA synchronous=NORMAL")
            self._con.executescript(_SCHEMA)
            self._con.commit()
        self._session_start = time.perf_counter()
        # The wall time of earlier sessions: saved when a session closes; a killed one
        # saved nothing, but its evaluations carry the run wall time they finished at.
        (last,) = self._con.execute("SELECT MAX(wall_at) FROM evaluations").fetchone()
        self._wall_before = max(float(self.get_meta("wall_s", "0")), float(last or 0.0))
        # The CPU time likewise: saved at close; a killed session's evaluations carry the
        # run CPU time they finished at (``extra["cpu_at"]``).
        self._cpu_start = time.process_time()
        self._cpu_workers = 0.0
        try:
            (cpu_last,) = self._con.execute(
                "SELECT MAX(json_extract(extra, '$.cpu_at')) FROM evaluations"
            ).fetchone()
        except sqlite3.Error:  # no JSON functions in this SQLite
            cpu_last = None
        self._cpu_before = max(float(self.get_meta("cpu_s", "0")), float(cpu_last or 0.0))
        # A run finished in an earlier session keeps its times (:meth:`mark_finished`).
        self._finished_before = self.finished

    # ------------------------------------------------------------------ lifecycle
    @classmethod
    def create(
        cls,
        folder: str | Path,
        settings: Mapping[str, Any],
        scenario_text: str = "",
        stamp: Mapping[str, Any] | None = None,
    ) -> RunStore:
        """Start a new run in ``folder`` (must not hold a run, or any other run's files:
        :meth:`check_new`); ``stamp``: the version and settings that write it
        (:func:`moo.runtime.run_stamp`), checked on resume."""
        folder = Path(folder)
        cls.check_new(folder)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StoreError(
                f"{folder}: cannot create the run folder ({exc.strerror or exc})"
            ) from None
        (folder / "scenario.toml").write_text(scenario_text)
        (folder / "settings.json").write_text(json.dumps(dict(settings), indent=2))
        store = cls(folder)
        store.set_meta("finished", "0")
        if stamp is not None:
            store.set_meta("stamp", json.dumps(dict(stamp)))
        return store

    @staticmethod
    def check_new(folder: str | Path) -> None:
        """Raise :class:`StoreError` unless a new run can start in ``folder``: absent, or a
        folder holding neither a run nor the files of another kind of run
        (:data:`FOREIGN_FILES`)."""
        folder = Path(folder)
        if (folder / "evaluations.sqlite").exists():
            raise StoreError(
                f"{folder}: already holds a run; continue it with --resume {folder} "
                "or choose another --out"
            )
        if folder.exists() and not folder.is_dir():
            raise StoreError(f"{folder}: is a file, not a folder; choose another --out")
        foreign = [n for n in FOREIGN_FILES if (folder / n).exists()]
        if foreign:
            raise StoreError(
                f"{folder}: holds the files of another run ({', '.join(foreign)}); "
                "choose another --out"
            )

    @classmethod
    def check(cls, folder: str | Path, tables: bool = False) -> dict[str, Any]:
        """The saved settings of the run folder ``folder``, after checking, without
        writing anything, that it is one: ``settings.json`` a JSON object and
        ``evaluations.sqlite`` an SQLite file, with ``tables`` (or when it is opened)
        holding the run tables (``tables`` opens a short read connection: for folders no
        process is writing).

        Raises
        ------
        StoreError
            One line naming the folder or the file and what is wrong.
        """
        folder = Path(folder)
        settings_path, db_path = folder / "settings.json", folder / "evaluations.sqlite"
        if not settings_path.exists() or not db_path.exists():
            raise StoreError(f"{folder}: not a run folder (no settings.json / evaluations.sqlite)")
        try:
            settings = json.loads(settings_path.read_text())
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise StoreError(f"{settings_path}: corrupted run settings ({_why(exc)})") from None
        if not isinstance(settings, dict):
            raise StoreError(
                f"{settings_path}: corrupted run settings (a JSON object expected, got "
                f"{type(settings).__name__})"
            )
        _check_database(db_path)
        if tables:
            con = sqlite3.connect(db_path, timeout=30.0)
            try:
                _check_tables(con, db_path)
            finally:
                con.close()
        return settings

    @classmethod
    def open(cls, folder: str | Path, read_only: bool = False) -> RunStore:
        """Open an existing run folder (checked first: :meth:`check`); ``read_only``:
        to read it only (writes raise :class:`StoreError`, closing saves nothing)."""
        cls.check(folder)
        return cls(Path(folder), read_only=read_only)

    @property
    def settings(self) -> dict[str, Any]:
        """The run settings as saved."""
        return json.loads((self.folder / "settings.json").read_text())

    def close(self) -> None:
        """Save the accumulated wall and CPU time (unless read-only, or finished in an
        earlier session: :meth:`mark_finished`) and close the database."""
        if not self.read_only and not self._finished_before:
            self.set_meta("wall_s", repr(self.wall_s()))
            self.set_meta("cpu_s", repr(self.cpu_s()))
        self._con.close()

    def _writable(self) -> None:
        if self.read_only:
            raise StoreError(f"{self.folder}: opened read-only")

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ meta
    def get_meta(self, name: str, default: str | None = None) -> str | None:
        row = self._con.execute("SELECT value FROM meta WHERE name = ?", (name,)).fetchone()
        return default if row is None else row[0]

    def set_meta(self, name: str, value: str) -> None:
        self._writable()
        self._con.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (name, value))
        self._con.commit()

    @property
    def stamp(self) -> dict[str, Any] | None:
        """The version and settings that wrote the run (``None``: none recorded)."""
        text = self.get_meta("stamp")
        try:
            return None if text is None else json.loads(text)
        except ValueError:
            return None

    def wall_s(self) -> float:
        """Run wall time, accumulated over all sessions of the run, s."""
        return self._wall_before + time.perf_counter() - self._session_start

    def cpu_s(self) -> float:
        """Run CPU time, accumulated over all sessions of the run, s: this process's CPU
        time (all its threads: the driver, the batched simulations, in-process
        evaluations) since the store was opened, plus the CPU time of the evaluations run
        in other processes (:meth:`add_worker_cpu`).  The budget of a comparison's
        equal-compute rule: unlike wall time it does not grow when the machine is shared.
        A read-only store reports the saved value."""
        if self.read_only:
            return self._cpu_before
        return self._cpu_before + time.process_time() - self._cpu_start + self._cpu_workers

    def add_worker_cpu(self, seconds: float) -> None:
        """Count ``seconds`` of CPU time an evaluation spent in a worker process."""
        self._cpu_workers += max(0.0, float(seconds))

    @property
    def finished(self) -> bool:
        return self.get_meta("finished", "0") == "1"

    def mark_finished(self) -> None:
        """Mark the run's evaluations done.  The session that finishes it counts on to its
        close (the run's solutions and figures are the run's time); a later session, one
        that only completes those outputs, does not: a finished run keeps its times (a
        comparison's budget per seed is the OCP study's CPU time)."""
        if self.finished:
            return
        self.set_meta("finished", "1")
        self.set_meta("wall_s", repr(self.wall_s()))
        self.set_meta("cpu_s", repr(self.cpu_s()))

    # ------------------------------------------------------------------ evaluations
    def put(self, rec: EvalRecord, commit: bool = True) -> EvalRecord:
        """Insert a finished evaluation (committed at once unless ``commit`` is false: then
        by the next :meth:`commit`); returns it with ``wall_at`` set."""
        self._writable()
        wall_at = self.wall_s()
        self._con.execute(
            "INSERT INTO evaluations VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (
                rec.key,
                int(rec.generation),
                int(rec.index),
                design_hash(rec.x),
                json.dumps([float(v) for v in np.asarray(rec.x, dtype=float)]),
                _num(rec.J),
                _num(rec.acc_max),
                rec.status,
                int(bool(rec.success)),
                int(rec.iterations),
                float(rec.time_s),
                wall_at,
                rec.warm_key,
                json.dumps(dict(rec.extra), default=str),
                rec.warm,
            ),
        )
        if commit:
            self._con.commit()
        return replace(rec, wall_at=wall_at)

    def commit(self) -> None:
        """Commit the evaluations put with ``commit=False``."""
        self._con.commit()

    def update(
        self,
        key: str,
        J: float,
        acc_max: float,
        success: bool,
        status: str,
        extra: Mapping[str, Any],
    ) -> None:
        """Replace the objectives, feasibility, status and facts of the finished evaluation
        ``key`` (a re-measurement; its design, times and warm start stay)."""
        self.update_many([(key, J, acc_max, success, status, extra)])

    def update_many(
        self, rows: Sequence[tuple[str, float, float, bool, str, Mapping[str, Any]]]
    ) -> None:
        """:meth:`update` for each ``(key, J, acc_max, success, status, extra)`` of
        ``rows``, in one transaction (a GA's re-measurement rewrites thousands)."""
        self._writable()
        self._con.executemany(
            "UPDATE evaluations SET J = ?, acc_max = ?, success = ?, status = ?, extra = ? "
            "WHERE key = ?",
            [
                (
                    _num(J),
                    _num(acc_max),
                    int(bool(success)),
                    status,
                    json.dumps(dict(extra), default=str),
                    key,
                )
                for key, J, acc_max, success, status, extra in rows
            ],
        )
        self._con.commit()

    def get(self, key: str, with_warm: bool = False) -> EvalRecord | None:
        """The evaluation ``key``, or ``None`` if it has not finished."""
        row = self._con.execute(self._select(with_warm) + " WHERE key = ?", (key,)).fetchone()
        return None if row is None else _record(row, with_warm)

    def warm_data(self, key: str) -> bytes | None:
        row = self._con.execute("SELECT warm FROM evaluations WHERE key = ?", (key,)).fetchone()
        return None if row is None else row[0]

    def records(self, with_warm: bool = False) -> list[EvalRecord]:
        """All finished evaluations in completion order."""
        rows = self._con.execute(self._select(with_warm) + " ORDER BY rowid").fetchall()
        return [_record(r, with_warm) for r in rows]

    def __iter__(self) -> Iterator[EvalRecord]:
        return iter(self.records())

    def count(self) -> tuple[int, int]:
        """``(done, failed)`` numbers of finished evaluations."""
        done, failed = self._con.execute(
            "SELECT COUNT(*), COALESCE(SUM(1 - success), 0) FROM evaluations"
        ).fetchone()
        return int(done), int(failed)

    def check_design(self, key: str, x: np.ndarray) -> EvalRecord | None:
        """The stored evaluation ``key`` after checking it is of design ``x``."""
        rec = self.get(key)
        if rec is not None and design_hash(rec.x) != design_hash(x):
            raise StoreError(
                f"{self.folder}: evaluation {key} was of another design; the run settings "
                "or the code changed since the run started (start a new run)"
            )
        return rec

    @staticmethod
    def _select(with_warm: bool) -> str:
        cols = (
            "key, generation, idx, x, J, acc_max, status, success, iterations, time_s, "
            "wall_at, warm_key, extra"
        )
        return f"SELECT {cols}{', warm' if with_warm else ''} FROM evaluations"

    # ------------------------------------------------------------------ files
    def write_pareto_csv(self, names: tuple[str, ...], path: Path | None = None) -> Path:
        """Write the non-dominated feasible evaluations as CSV (design in SI units)."""

        recs = [r for r in self.records() if r.success]
        path = path or self.folder / "pareto.csv"
        F = np.array([r.objectives for r in recs]).reshape(-1, 2)
        mask = pareto_mask(F) if len(recs) else np.zeros(0, bool)
        front = sorted((r for r, m in zip(recs, mask, strict=True) if m), key=lambda r: r.J)
        with path.open("w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow(["key", *names, "J", "acc_max", "status", "iterations"])
            for r in front:
                wr.writerow(
                    [
                        r.key,
                        *(f"{v:.10g}" for v in r.x),
                        f"{r.J:.10g}",
                        f"{r.acc_max:.10g}",
                        r.status,
                        r.iterations,
                    ]
                )
        return path


def _num(v: float) -> float | None:
    v = float(v)
    return v if np.isfinite(v) else None


def _record(row: tuple, with_warm: bool) -> EvalRecord:
    return EvalRecord(
        key=row[0],
        generation=row[1],
        index=row[2],
        x=np.array(json.loads(row[3]), dtype=float),
        J=np.nan if row[4] is None else row[4],
        acc_max=np.nan if row[5] is None else row[5],
        status=row[6],
        success=bool(row[7]),
        iterations=row[8],
        time_s=row[9],
        wall_at=row[10],
        warm_key=row[11],
        extra=json.loads(row[12]),
        warm=row[13] if with_warm else None,
    )
