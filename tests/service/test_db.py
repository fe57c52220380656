"""The SQLite setup: WAL, and writers in separate processes never see "database is locked"."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from sqlalchemy import text

from service.settings import sqlite_url
from service.storage.db import Database


def test_pragmas(tmp_path: Path) -> None:
    db = Database(sqlite_url(tmp_path / "p.db"))
    try:
        with db.engine.connect() as conn:
            assert conn.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
            assert conn.exec_driver_sql("PRAGMA synchronous").scalar() == 1  # NORMAL
            assert conn.exec_driver_sql("PRAGMA busy_timeout").scalar() >= 5000
    finally:
        db.dispose()


def test_read_then_write_transactions_from_two_engines_never_lock(tmp_path: Path) -> None:
    # Two Database objects stand for two server processes on one file: each has its
    # own in-process write lock, so only BEGIN IMMEDIATE keeps them apart. A deferred
    # transaction that reads and then writes would fail here with "database is locked"
    # (SQLITE_BUSY on the lock upgrade, which the busy timeout does not cover).
    url = sqlite_url(tmp_path / "c.db")
    dbs = [Database(url), Database(url)]
    with dbs[0].write() as s:
        s.execute(text("CREATE TABLE counter (n INTEGER NOT NULL)"))
        s.execute(text("INSERT INTO counter VALUES (0)"))

    def bump(i: int) -> None:
        for _ in range(25):
            with dbs[i % 2].write() as s:
                n = s.execute(text("SELECT n FROM counter")).scalar_one()
                s.execute(text("UPDATE counter SET n = :n"), {"n": n + 1})

    try:
        with ThreadPoolExecutor(8) as pool:
            list(pool.map(bump, range(8)))
        with dbs[1].read() as s:
            assert s.execute(text("SELECT n FROM counter")).scalar_one() == 8 * 25
    finally:
        for db in dbs:
            db.dispose()
