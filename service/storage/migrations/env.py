"""Alembic environment: runs on the connection ``upgrade`` hands over, or on the URL."""

from __future__ import annotations

from alembic import context
from sqlalchemy import Connection

from service.storage.models import Base

config = context.config
target_metadata = Base.metadata


def _run(connection: Connection) -> None:
    # Batch mode lets SQLite drop and alter columns (by copying the table).
    context.configure(connection=connection, target_metadata=target_metadata,
                      render_as_batch=True)
    with context.begin_transaction():
        context.run_migrations()


def run_offline() -> None:
    context.configure(url=config.get_main_option("sqlalchemy.url"),
                      target_metadata=target_metadata, literal_binds=True,
                      render_as_batch=True)
    with context.begin_transaction():
        context.run_migrations()


def run_online() -> None:
    connection = config.attributes.get("connection")
    if connection is not None:
        _run(connection)
        return
    from service.settings import get_settings
    from service.storage.db import Database

    url = config.get_main_option("sqlalchemy.url") or get_settings().database_url
    database = Database(url)
    try:
        with database.write_engine.begin() as conn:
            _run(conn)
    finally:
        database.dispose()


if context.is_offline_mode():
    run_offline()
else:
    run_online()
