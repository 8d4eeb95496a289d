"""Where a study lives, and the lock that lets several workers claim trials without over-running the budget.

``--storage`` forms:

- none: an embedded SQLite file ``<out>/study.db`` (one process at a time; a second process is refused).
- ``postgresql://user@host:port/db`` (or any SQLAlchemy URL): :class:`optuna.storages.RDBStorage` with a heartbeat,
  so the trial of a killed worker turns FAIL after the grace period and is re-queued with the same parameters
  (:class:`optuna.storages.RetryHeartbeatStaleTrialCallback`).
- ``path.log`` / ``path.journal`` (or ``journal:path``): :class:`optuna.storages.journal.JournalStorage` on a file,
  for several processes on one machine (or a shared file system) without a database server. Optuna has no heartbeat
  for journals: a killed worker's trial stays RUNNING and keeps its slot (Optuna cannot tell it from a live one).

Claim lock: deciding "one more trial is needed" and creating it must be atomic across workers, else two workers
that both see ``N - 1`` finished trials start one each. PostgreSQL: a session advisory lock; journal/SQLite: an
``flock`` on ``<file>.claim.lock`` (not ``<file>.lock``: that is Optuna's journal lock file).
Both are released by the OS/server when a worker dies.
"""

from __future__ import annotations

import fcntl
import os
import warnings
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sb3_hier.common.extras import require

with require("tune", feature=__name__):
    import optuna
    from optuna.storages import BaseStorage, RDBStorage, RetryHeartbeatStaleTrialCallback

STORAGE_KINDS = ("sqlite", "postgresql", "rdb", "journal")


@dataclass(frozen=True)
class StorageSpec:
    """A parsed ``--storage``.

    :param kind: ``sqlite``, ``postgresql``, ``rdb`` (another SQLAlchemy URL) or ``journal``.
    :param url: the SQLAlchemy URL (RDB kinds) or the journal file path.
    """

    kind: str
    url: str

    @property
    def multi_process(self) -> bool:
        """True when several processes may share the study."""
        return self.kind != "sqlite"

    @property
    def heartbeat(self) -> bool:
        """True when a killed worker's trial is detected (RDB heartbeat; not SQLite, which holds one process)."""
        return self.kind in ("postgresql", "rdb")

    @property
    def display(self) -> str:
        """The storage as ``optuna-dashboard`` takes it."""
        return self.url

    @property
    def lock_path(self) -> Path | None:
        """The file whose ``flock`` serialises claims (SQLite, journal)."""
        if self.kind == "journal":
            return Path(self.url + ".claim.lock")
        if self.kind == "sqlite":
            path = self.url.removeprefix("sqlite:///")
            return None if path in ("", ":memory:") else Path(path + ".claim.lock")
        return None


def parse_storage(storage: str | None, out: str | Path) -> StorageSpec:
    """Parse ``--storage``.

    :param storage: None (SQLite in ``out``), an SQLAlchemy URL, or a journal file (``*.log``, ``*.journal``,
        ``journal:PATH``).
    :param out: output folder (holds the default SQLite file).
    :raises ValueError: on a form that is none of these, naming the value and the valid forms.
    """
    if storage is None or storage == "":
        path = Path(out).resolve() / "study.db"
        return StorageSpec("sqlite", f"sqlite:///{path}")
    if storage.startswith("journal:"):
        return StorageSpec("journal", str(Path(storage.removeprefix("journal:")).resolve()))
    if storage.endswith((".log", ".journal")) and "://" not in storage:
        return StorageSpec("journal", str(Path(storage).resolve()))
    if storage.startswith("sqlite:"):
        return StorageSpec("sqlite", storage)
    if storage.startswith(("postgresql:", "postgresql+", "postgres:")):
        return StorageSpec("postgresql", storage.replace("postgres://", "postgresql://", 1))
    if "://" in storage:
        return StorageSpec("rdb", storage)
    raise ValueError(
        f"--storage {storage!r}: expected an SQLAlchemy URL (postgresql://user@host:port/db, sqlite:///file.db), a journal "
        "file (path.log, path.journal or journal:path), or nothing for <out>/study.db"
    )


def make_storage(
    spec: StorageSpec, heartbeat_interval: int = 60, grace_period: int | None = None, max_retry: int = 3
) -> BaseStorage:
    """Open the storage of ``spec``.

    :param spec: a parsed storage.
    :param heartbeat_interval: seconds between a running trial's heartbeats (RDB kinds except SQLite).
    :param grace_period: seconds without heartbeat after which a running trial is failed (default 2 × interval + 5).
    :param max_retry: times a killed worker's trial is re-queued.
    :raises ValueError: on a bad ``heartbeat_interval``/``grace_period``.
    """
    if spec.kind == "journal":
        from optuna.storages.journal import JournalFileBackend, JournalStorage

        Path(spec.url).parent.mkdir(parents=True, exist_ok=True)
        return JournalStorage(JournalFileBackend(spec.url))
    if spec.kind == "sqlite":
        path = spec.url.removeprefix("sqlite:///")
        if path not in ("", ":memory:"):
            Path(path).parent.mkdir(parents=True, exist_ok=True)
        return RDBStorage(spec.url, engine_kwargs={"connect_args": {"timeout": 30}})
    if not (isinstance(heartbeat_interval, int) and heartbeat_interval >= 1):
        raise ValueError(f"--heartbeat-interval {heartbeat_interval!r}: must be an integer >= 1 (seconds)")
    grace = 2 * heartbeat_interval + 5 if grace_period is None else grace_period
    if not (isinstance(grace, int) and grace > heartbeat_interval):
        raise ValueError(f"--grace-period {grace!r}: must be an integer > --heartbeat-interval ({heartbeat_interval})")
    if spec.url.startswith(("postgresql://", "postgresql+psycopg://")):
        # Optuna turns SQLAlchemy's missing-driver error into a generic "install an appropriate module": name it here.
        with require("tune", feature="--storage postgresql://..."):
            import psycopg  # noqa: F401
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return RDBStorage(
            spec.url,
            engine_kwargs={"pool_pre_ping": True},
            heartbeat_interval=heartbeat_interval,
            grace_period=grace,
            heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(max_retry=max_retry),
        )


class ClaimLock:
    """Serialises "is one more trial needed? then create it" across the workers of a study.

    :param spec: the storage.
    :param study_name: the study (the PostgreSQL lock key is derived from it).
    """

    def __init__(self, spec: StorageSpec, study_name: str) -> None:
        self.spec = spec
        self.study_name = study_name
        self._fd: int | None = None
        self._conn: Any = None
        self._held = False
        if spec.kind == "postgresql":
            import sqlalchemy
            from sqlalchemy.pool import NullPool

            engine = sqlalchemy.create_engine(spec.url, poolclass=NullPool)
            self._conn = engine.connect().execution_options(isolation_level="AUTOCOMMIT")
            self._key = zlib.crc32(f"sb3_hier.tune:{study_name}".encode()) - 2**31
        elif spec.lock_path is not None:
            spec.lock_path.parent.mkdir(parents=True, exist_ok=True)
            self._fd = os.open(spec.lock_path, os.O_RDWR | os.O_CREAT, 0o644)

    def acquire(self) -> None:
        """Block until this worker holds the lock."""
        if self._held:
            return
        if self._conn is not None:
            import sqlalchemy

            self._conn.execute(sqlalchemy.text("SELECT pg_advisory_lock(:k)"), {"k": self._key})
        elif self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_EX)
        self._held = True

    def try_acquire(self) -> bool:
        """Take the lock if free (used to refuse a second process on SQLite)."""
        if self._fd is None:
            self.acquire()
            return True
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        self._held = True
        return True

    def release(self) -> None:
        """Release the lock (no-op when not held)."""
        if not self._held:
            return
        self._held = False
        if self._conn is not None:
            import sqlalchemy

            self._conn.execute(sqlalchemy.text("SELECT pg_advisory_unlock(:k)"), {"k": self._key})
        elif self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)

    def close(self) -> None:
        """Release and close."""
        self.release()
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
