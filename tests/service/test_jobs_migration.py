"""Migration 0003: a 0002 database with rows upgrades in place; jobs can then run on it."""

from __future__ import annotations

import json
from pathlib import Path

from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import inspect, text

from schemas.api import DesignPublic
from service.jobs.store import JobStore
from service.settings import sqlite_url
from service.storage.db import Database
from service.storage.migrations import upgrade
from service.storage.models import Base
from service.storage.store import Store

GENOTYPE = {"grid": {"width": 2, "height": 2, "breaks": []}}
ID = "00000000-0000-4000-8000-000000000003"


def test_a_0002_database_with_rows_upgrades_to_0003(tmp_path: Path) -> None:
    db = Database(sqlite_url(tmp_path / "old.db"))
    try:
        upgrade(db, "0002")
        with db.write() as s:
            s.execute(text(
                "INSERT INTO genotypes (id, kind, name, genotype, created_at, updated_at, "
                "version, builtin) VALUES (:id, 'designs', 'old', :g, '2024-01-01 10:00:00', "
                "'2024-01-01 10:00:00', 4, 0)"), {"id": ID, "g": json.dumps(GENOTYPE)})
            s.execute(text("INSERT INTO genotype_tags VALUES (:id, 'kept')"), {"id": ID})
        upgrade(db)
        with db.engine.connect() as conn:
            assert MigrationContext.configure(conn).get_current_revision() == "0003"
            assert compare_metadata(MigrationContext.configure(conn), Base.metadata) == []
            assert "jobs" in inspect(conn).get_table_names()
            indexes = {i["name"] for i in inspect(conn).get_indexes("genotypes")}
            assert "ix_genotypes_job_id" in indexes
        doc = Store(db).get("designs", ID)
        assert (doc.name, doc.tags, doc.version) == ("old", ["kept"], 4)
        assert (doc.job_id, doc.generation, doc.fitness, doc.lineage) == (None,) * 4
        public = DesignPublic.model_validate(doc.__dict__).model_dump(mode="json")
        assert public["lineage"] is None and public["job_id"] is None
        job, created = JobStore(db).create(
            kind="designs", name=None, spec={"generations": 1}, initial_docs=[],
            idempotency_key="k", max_active=1)
        assert created and job["status"] == "queued" and job["key_ids"] == {}
        with db.read() as s:
            assert s.execute(text("PRAGMA integrity_check")).scalar() == "ok"
    finally:
        db.dispose()
