"""Alembic migrations of the service's database, applied at start-up by :func:`upgrade`."""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config

from service.storage.db import Database

__all__ = ["alembic_config", "upgrade"]

_HERE = Path(__file__).resolve().parent


def alembic_config(database: Database | None = None) -> Config:
    """An Alembic configuration for our scripts (no alembic.ini needed)."""
    cfg = Config()
    cfg.set_main_option("script_location", str(_HERE))
    if database is not None:
        cfg.set_main_option("sqlalchemy.url", database.url.replace("%", "%%"))
    return cfg


def upgrade(database: Database, revision: str = "head") -> None:
    """Bring the database to ``revision`` in one writing transaction.

    On SQLite the transaction begins with ``BEGIN IMMEDIATE``, so two servers
    starting on one file migrate one after the other, and foreign keys are off
    while it runs (SQLite's advice for schema changes): a batch migration
    rebuilds a table by copying it and dropping the original, and that drop
    must not cascade into the rows that refer to it.
    """
    cfg = alembic_config(database)
    with database.write_engine.connect() as connection:
        raw = connection.connection.dbapi_connection if database.is_sqlite else None
        if raw is not None:  # outside any transaction, or SQLite ignores it
            raw.execute("PRAGMA foreign_keys=OFF")
        try:
            with connection.begin():
                cfg.attributes["connection"] = connection
                command.upgrade(cfg, revision)
                if raw is not None and connection.exec_driver_sql(
                    "PRAGMA foreign_key_check"
                ).first():
                    raise RuntimeError("migration left rows whose foreign key is broken")
        finally:
            if raw is not None:
                raw.execute("PRAGMA foreign_keys=ON")
