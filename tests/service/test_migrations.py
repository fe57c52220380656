"""Alembic migrations: an old database upgrades in place at start-up; models match."""

from __future__ import annotations

import json
from pathlib import Path

import httpx
import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import text

from service.settings import sqlite_url
from service.storage.db import Database
from service.storage.migrations import upgrade
from service.storage.models import Base
from tests.service.conftest import Server

GENOTYPE = {"grid": {"width": 2, "height": 2, "breaks": []}}


def _revision(db: Database) -> str:
    with db.engine.connect() as conn:
        return MigrationContext.configure(conn).get_current_revision() or ""


@pytest.mark.slow
def test_a_0001_database_upgrades_in_place_at_start_up(tmp_path: Path) -> None:
    url = sqlite_url(tmp_path / "old.db")
    old = Database(url)
    upgrade(old, "0001")
    rows = [
        ("00000000-0000-4000-8000-000000000001", "old one", ["b", "a"], "2024-01-01 10:00:00"),
        ("00000000-0000-4000-8000-000000000002", "old two", ["a"], "2024-01-02 10:00:00"),
    ]
    with old.write() as s:
        for id_, name, tags, at in rows:
            s.execute(
                text("INSERT INTO genotypes (id, kind, name, tags, genotype, created_at, "
                     "updated_at, version) VALUES (:id, 'designs', :name, :tags, :g, :at, :at, 3)"),
                {"id": id_, "name": name, "tags": json.dumps(tags), "g": json.dumps(GENOTYPE),
                 "at": at},
            )
    assert _revision(old) == "0001"
    old.dispose()

    srv = Server(tmp_path, tmp_path / "old.db").start()  # celtic serve migrates on start
    try:
        with httpx.Client(base_url=srv.url) as c:
            one = c.get(f"/v1/designs/{rows[0][0]}")
            assert one.status_code == 200, one.text
            assert one.json()["name"] == "old one" and one.json()["tags"] == ["a", "b"]
            assert one.headers["etag"] == '"3"'
            tagged = c.get("/v1/designs", params={"tag": "a"}).json()
            assert [d["name"] for d in tagged["data"]] == ["old two", "old one"]
            assert c.get("/v1/designs", params={"tag": "b"}).json()["count"] == 1
            new = c.post("/v1/designs", json={"name": "new", "genotype": GENOTYPE})
            assert new.status_code == 201
    finally:
        srv.stop()
    new_db = Database(url)
    try:
        assert _revision(new_db) == "0003"
        with new_db.read() as s:
            # The rows migrated from 0001 are the clients' own; the only built-ins are
            # those the service ships (sleeves and forms), seeded after the upgrade.
            kinds = s.execute(text("SELECT DISTINCT kind FROM genotypes WHERE builtin")).scalars()
            assert set(kinds) <= {"sleeves", "forms"}
            migrated = s.execute(
                text("SELECT count(*) FROM genotypes WHERE kind = 'designs' AND builtin")
            ).scalar()
            assert migrated == 0
            assert s.execute(text("PRAGMA integrity_check")).scalar() == "ok"
    finally:
        new_db.dispose()


def test_upgrade_is_idempotent_and_models_match_migrations(tmp_path: Path) -> None:
    db = Database(sqlite_url(tmp_path / "fresh.db"))
    try:
        upgrade(db)
        upgrade(db)
        with db.engine.connect() as conn:
            diff = compare_metadata(MigrationContext.configure(conn), Base.metadata)
        assert diff == []
    finally:
        db.dispose()
