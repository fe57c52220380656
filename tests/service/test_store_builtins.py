"""Built-in documents: stored on start, listed, and read-only for clients."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import pytest

from service.settings import sqlite_url
from service.storage import migrations
from service.storage.db import Database
from service.storage.store import Document, ReadOnly, Store

ID = "00000000-0000-5000-8000-000000000001"


def _builtin(genotype: dict) -> Document:
    now = datetime.now(UTC)
    return Document(ID, "designs", "plait", ["builtin"], genotype, now, now, 1, True)


@pytest.fixture
def store(tmp_path: Path):
    db = Database(sqlite_url(tmp_path / "b.db"))
    migrations.upgrade(db)
    try:
        yield Store(db)
    finally:
        db.dispose()


def test_builtins_are_stored_once_listed_and_read_only(store: Store) -> None:
    genotype = {"grid": {"width": 2, "height": 3}}
    store.ensure_builtins("designs", [_builtin(genotype)])
    store.ensure_builtins("designs", [_builtin(genotype)])  # a restart: nothing changes
    docs, count, _ = store.list("designs", limit=10)
    assert count == 1 and docs[0].builtin and docs[0].version == 1
    with pytest.raises(ReadOnly):
        store.replace("designs", ID, None, "mine", [], genotype)
    with pytest.raises(ReadOnly):
        store.delete("designs", ID)
    assert store.get("designs", ID).name == "plait"
    # A client's copy is an ordinary document.
    copy = store.create("designs", "copy", [], store.get("designs", ID).genotype)
    assert not copy.builtin
    store.delete("designs", copy.id)


def test_shipped_data_updates_a_builtin_in_place(store: Store) -> None:
    store.ensure_builtins("designs", [_builtin({"grid": {"width": 2, "height": 3}})])
    store.ensure_builtins("designs", [_builtin({"grid": {"width": 3, "height": 3}})])
    doc = store.get("designs", ID)
    assert doc.genotype["grid"]["width"] == 3 and doc.version == 2 and doc.builtin
