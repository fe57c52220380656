"""The store: documents of every kind in one table, with optimistic concurrency.

A document is ``{id, kind, name, tags, genotype, created_at, updated_at,
version}``. Genotypes arrive here already validated (as JSON-able dicts); the
store knows nothing of their shape. Updates name the version they replace and
the check is part of the ``UPDATE … WHERE id = ? AND version = ?`` itself, so two
clients updating one document can never both win.
"""

from __future__ import annotations

import base64
import binascii
import builtins
import json
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any, TypeVar

from sqlalchemy import delete, func, insert, select, update
from sqlalchemy.orm import Session

from service.storage.db import Database, rows_changed
from service.storage.errors import InvalidCursor, NotFound, ReadOnly, VersionMismatch
from service.storage.models import GenotypeRow, TagRow

__all__ = [
    "Document",
    "InvalidCursor",
    "NotFound",
    "ReadOnly",
    "Store",
    "VersionMismatch",
    "decode_cursor",
    "encode_cursor",
    "pack_cursor",
    "unpack_cursor",
]

T = TypeVar("T")


@dataclass(frozen=True)
class Document:
    """A stored document; ``genotype`` is JSON-able, times are aware UTC."""

    id: str
    kind: str
    name: str
    tags: list[str]
    genotype: dict[str, Any]
    created_at: datetime
    updated_at: datetime
    version: int
    builtin: bool = False
    #: Set on individuals an evolution job kept: its id, their generation, fitness
    #: and lineage ``{key, parents: [genotype ids], operator, scores, costs}``.
    job_id: str | None = None
    generation: int | None = None
    fitness: float | None = None
    lineage: dict[str, Any] | None = None

    @property
    def etag(self) -> str:
        """The strong entity tag of this version: ``"<version>"``."""
        return f'"{self.version}"'


def _now() -> datetime:
    return datetime.now(UTC).replace(tzinfo=None)  # stored naive UTC, see models


def _aware(t: datetime) -> datetime:
    return t if t.tzinfo else t.replace(tzinfo=UTC)


#: The time as the tables store it (naive UTC), and a stored time with its zone.
now, aware = _now, _aware


def pack_cursor(*position: Any) -> str:
    """An opaque cursor: a keyset position (JSON values) as URL-safe base64."""
    raw = json.dumps(position).encode()
    return base64.urlsafe_b64encode(raw).decode().rstrip("=")


def unpack_cursor(cursor: str, parse: Callable[..., T],
                  message: str = "not a cursor of this listing") -> T:
    """``parse(*position)`` of a :func:`pack_cursor` cursor; :class:`InvalidCursor`
    (with ``message``) when it is not one or ``parse`` raises ``ValueError``."""
    try:
        raw = base64.urlsafe_b64decode(cursor + "=" * (-len(cursor) % 4))
        return parse(*json.loads(raw))
    except (binascii.Error, ValueError, TypeError, UnicodeDecodeError):
        raise InvalidCursor(message) from None


def stored_time(text: str) -> datetime:
    """A time of a cursor as the tables store it (naive UTC)."""
    return datetime.fromisoformat(text).replace(tzinfo=None)


def encode_cursor(created_at: datetime, id_: str) -> str:
    """An opaque cursor: the keyset position after (created_at, id)."""
    return pack_cursor(created_at.replace(tzinfo=None).isoformat(), id_)


def decode_cursor(cursor: str) -> tuple[datetime, str]:
    """The keyset position of a cursor; :class:`InvalidCursor` if it is not ours."""
    return unpack_cursor(cursor, lambda created, id_: (stored_time(created), str(uuid.UUID(id_))))


class Store:
    """Create, read, list, replace and delete documents of any kind."""

    def __init__(self, database: Database) -> None:
        self.db = database

    # -- reading ----------------------------------------------------------------------

    def get(self, kind: str, id_: str) -> Document:
        """The document, or :class:`NotFound`."""
        with self.db.read() as s:
            return self._get(s, kind, id_)

    def list(
        self, kind: str, *, limit: int, cursor: str | None = None, tags: Sequence[str] = ()
    ) -> tuple[builtins.list[Document], int, str | None]:
        """One page, newest first: ``(documents, count of all matches, next cursor)``.

        Every tag in ``tags`` must be on a document for it to match.
        """
        where = [GenotypeRow.kind == kind]
        for tag in tags:
            where.append(GenotypeRow.id.in_(select(TagRow.genotype_id).where(TagRow.tag == tag)))
        page_where = list(where)
        if cursor is not None:
            at, after_id = decode_cursor(cursor)
            page_where.append(
                (GenotypeRow.created_at < at)
                | ((GenotypeRow.created_at == at) & (GenotypeRow.id < after_id))
            )
        with self.db.read() as s:
            count = s.scalar(select(func.count()).select_from(GenotypeRow).where(*where)) or 0
            rows = s.scalars(
                select(GenotypeRow)
                .where(*page_where)
                .order_by(GenotypeRow.created_at.desc(), GenotypeRow.id.desc())
                .limit(limit + 1)
            ).all()
            more = len(rows) > limit
            rows = rows[:limit]
            docs = self._documents(s, rows)
        nxt = encode_cursor(rows[-1].created_at, rows[-1].id) if more else None
        return docs, count, nxt

    # -- writing ----------------------------------------------------------------------

    def create(
        self, kind: str, name: str, tags: Sequence[str], genotype: dict[str, Any]
    ) -> Document:
        """Store a new document at version 1 under a random UUID."""
        now = _now()
        id_ = str(uuid.uuid4())
        with self.db.write() as s:
            s.execute(
                insert(GenotypeRow).values(
                    id=id_, kind=kind, name=name, genotype=genotype,
                    created_at=now, updated_at=now, version=1, builtin=False,
                )
            )
            self._set_tags(s, id_, tags)
        return Document(id_, kind, name, sorted(set(tags)), genotype, _aware(now), _aware(now), 1)

    def replace(
        self,
        kind: str,
        id_: str,
        expected_version: int | None,
        name: str,
        tags: Sequence[str],
        genotype: dict[str, Any],
    ) -> Document:
        """Replace a document's content if it is still at ``expected_version``.

        ``None`` replaces whatever version is stored (``If-Match: *``). Raises
        :class:`NotFound` or :class:`VersionMismatch`.
        """
        now = _now()
        cond = [GenotypeRow.id == id_, GenotypeRow.kind == kind, GenotypeRow.builtin.is_(False)]
        if expected_version is not None:
            cond.append(GenotypeRow.version == expected_version)
        with self.db.write() as s:
            done = s.execute(
                update(GenotypeRow)
                .where(*cond)
                .values(name=name, genotype=genotype, updated_at=now,
                        version=GenotypeRow.version + 1)
                .execution_options(synchronize_session=False)
            )
            if rows_changed(done) != 1:
                self._raise_missing_or_stale(s, kind, id_)
            self._set_tags(s, id_, tags)
            return self._get(s, kind, id_)

    def delete(self, kind: str, id_: str, expected_version: int | None = None) -> None:
        """Delete a document (only at ``expected_version`` unless ``None``)."""
        cond = [GenotypeRow.id == id_, GenotypeRow.kind == kind, GenotypeRow.builtin.is_(False)]
        if expected_version is not None:
            cond.append(GenotypeRow.version == expected_version)
        with self.db.write() as s:
            # Tags first: portable without relying on ON DELETE CASCADE being enforced.
            ids = select(GenotypeRow.id).where(*cond).scalar_subquery()
            s.execute(delete(TagRow).where(TagRow.genotype_id == ids))
            done = s.execute(delete(GenotypeRow).where(*cond))
            if rows_changed(done) != 1:
                self._raise_missing_or_stale(s, kind, id_)

    def ensure_builtins(self, kind: str, items: Sequence[Document]) -> None:
        """Store the built-in documents of a kind: inserted when missing, their
        genotype brought up to date when the shipped data changed (version + 1)."""
        now = _now()
        with self.db.write() as s:
            for item in items:
                row = s.get(GenotypeRow, item.id)
                if row is None:
                    s.execute(
                        insert(GenotypeRow).values(
                            id=item.id, kind=kind, name=item.name, genotype=item.genotype,
                            created_at=now, updated_at=now, version=1, builtin=True,
                        )
                    )
                    self._set_tags(s, item.id, item.tags)
                elif row.genotype != item.genotype or row.name != item.name:
                    s.execute(
                        update(GenotypeRow)
                        .where(GenotypeRow.id == item.id)
                        .values(name=item.name, genotype=item.genotype, updated_at=now,
                                version=GenotypeRow.version + 1)
                        .execution_options(synchronize_session=False)
                    )
                    self._set_tags(s, item.id, item.tags)

    # -- helpers ----------------------------------------------------------------------

    @staticmethod
    def _raise_missing_or_stale(s: Session, kind: str, id_: str) -> None:
        row = s.execute(
            select(GenotypeRow.version, GenotypeRow.builtin).where(
                GenotypeRow.id == id_, GenotypeRow.kind == kind
            )
        ).first()
        if row is None:
            raise NotFound(id_)
        if row.builtin:
            raise ReadOnly(f"{id_} is built in: copy it to change it")
        raise VersionMismatch(row.version)

    @staticmethod
    def _set_tags(s: Session, id_: str, tags: Sequence[str]) -> None:
        s.execute(delete(TagRow).where(TagRow.genotype_id == id_))
        if tags:
            s.execute(insert(TagRow), [{"genotype_id": id_, "tag": t} for t in sorted(set(tags))])

    def _get(self, s: Session, kind: str, id_: str) -> Document:
        row = s.get(GenotypeRow, id_)
        if row is None or row.kind != kind:
            raise NotFound(id_)
        return self._documents(s, [row])[0]

    @staticmethod
    def _documents(s: Session, rows: Sequence[GenotypeRow]) -> builtins.list[Document]:
        tags: dict[str, builtins.list[str]] = {r.id: [] for r in rows}
        if rows:
            for gid, tag in s.execute(
                select(TagRow.genotype_id, TagRow.tag)
                .where(TagRow.genotype_id.in_(list(tags)))
                .order_by(TagRow.tag)
            ):
                tags[gid].append(tag)
        return [
            Document(r.id, r.kind, r.name, tags[r.id], r.genotype, _aware(r.created_at),
                     _aware(r.updated_at), r.version, bool(r.builtin), r.job_id, r.generation,
                     r.fitness, r.lineage)
            for r in rows
        ]
