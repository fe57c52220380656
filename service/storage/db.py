"""The database connection: an SQLAlchemy 2 engine and its read and write sessions.

On SQLite the database runs in WAL mode (readers never block the writer) with a
busy timeout, ``synchronous=NORMAL``, and every *writing* transaction begun with
``BEGIN IMMEDIATE``: the write lock is taken at the start, so two writers queue
on the busy timeout instead of one failing with "database is locked" when its
deferred read lock cannot be upgraded. This is SQLAlchemy's documented recipe —
pysqlite's own transaction handling is switched off and SQLAlchemy emits BEGIN.

Other databases (PostgreSQL) get a plain engine; the SQL the store sends is
portable.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Any

from sqlalchemy import CursorResult, Engine, Result, create_engine, event, text
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, sessionmaker
from sqlalchemy.pool import StaticPool

__all__ = ["BUSY_TIMEOUT_MS", "Database", "rows_changed"]

#: How long a writer waits for the write lock before giving up.
BUSY_TIMEOUT_MS = 30_000

_WRITE = "celtic_write"


def _sqlite_engine(url: str) -> Engine:
    parsed = make_url(url)
    database = parsed.database or ""
    memory = database in ("", ":memory:")
    kwargs: dict[str, Any] = {"connect_args": {"check_same_thread": False}}
    if memory:  # one connection shared by all threads, or each would see its own database
        kwargs["poolclass"] = StaticPool
    else:
        Path(database).parent.mkdir(parents=True, exist_ok=True)
    engine = create_engine(url, **kwargs)

    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_connection: Any, _record: Any) -> None:
        dbapi_connection.isolation_level = None  # SQLAlchemy emits BEGIN, see _on_begin
        cursor = dbapi_connection.cursor()
        if not memory:
            cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute(f"PRAGMA busy_timeout={BUSY_TIMEOUT_MS}")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.close()

    @event.listens_for(engine, "begin")
    def _on_begin(conn: Any) -> None:
        write = conn.get_execution_options().get(_WRITE, False)
        conn.exec_driver_sql("BEGIN IMMEDIATE" if write else "BEGIN")

    return engine


def rows_changed(result: Result[Any]) -> int:
    """How many rows an UPDATE or DELETE changed (its result is a cursor's)."""
    if not isinstance(result, CursorResult):  # pragma: no cover - SQLAlchemy's contract
        raise TypeError(f"not the result of a data-changing statement: {type(result)}")
    return result.rowcount


class Database:
    """An engine with two session factories: :meth:`read` and :meth:`write`.

    Args:
        url: an SQLAlchemy URL, e.g. ``sqlite:///data/celtic.db`` or
            ``postgresql+psycopg://user@host/db``.
    """

    def __init__(self, url: str) -> None:
        self.url = url
        self.is_sqlite = make_url(url).get_backend_name() == "sqlite"
        self.engine = _sqlite_engine(url) if self.is_sqlite else create_engine(
            url, pool_pre_ping=True
        )
        # The write engine shares the pool and the listeners; only its option differs.
        self.write_engine = self.engine.execution_options(**{_WRITE: True})
        self._reader = sessionmaker(self.engine, expire_on_commit=False)
        self._writer = sessionmaker(self.write_engine, expire_on_commit=False)
        # SQLite's busy handler polls with sleeps of up to 100 ms; writers of this
        # process queue on a lock instead, and only other processes meet the timeout.
        self._write_lock = threading.Lock() if self.is_sqlite else nullcontext()

    @contextmanager
    def read(self) -> Iterator[Session]:
        """A session for reading (a deferred transaction, rolled back at the end)."""
        with self._reader() as session:
            yield session

    @contextmanager
    def write(self) -> Iterator[Session]:
        """A session in one writing transaction: committed on success, else rolled back."""
        with self._write_lock, self._writer.begin() as session:
            yield session

    def ping(self) -> None:
        """Raise unless the database answers ``SELECT 1``."""
        with self.engine.connect() as conn:
            conn.execute(text("SELECT 1"))

    def dispose(self) -> None:
        """Close every pooled connection."""
        self.engine.dispose()
