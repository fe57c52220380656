"""The gallery: the individuals evolution jobs kept, best (or newest) first.

:func:`gallery_query` is the one query behind ``GET /v1/gallery`` and the HTML
gallery page: filters by kind, job and generation, sorts by fitness
(descending, ties by id) or creation time (newest first), and pages by keyset —
the cursor is the position after the last item, so pages never skip or repeat
while new individuals arrive. Only evolved genotypes (with a job) are listed.
"""

from __future__ import annotations

import base64
import binascii
import json
import uuid
from datetime import datetime
from typing import Any, Literal

from sqlalchemy import and_, or_, select

from service.db import Database
from service.models import GenotypeRow
from service.store import InvalidCursor, Store, aware

__all__ = ["MAX_GALLERY_PAGE", "gallery_item", "gallery_query"]

MAX_GALLERY_PAGE = 100
Sort = Literal["fitness", "created"]


def _encode(sort: str, value: Any, id_: str) -> str:
    raw = json.dumps([sort, value, id_]).encode()
    return base64.urlsafe_b64encode(raw).decode().rstrip("=")


def _decode(cursor: str, sort: str) -> tuple[Any, str]:
    try:
        raw = base64.urlsafe_b64decode(cursor + "=" * (-len(cursor) % 4))
        kind, value, id_ = json.loads(raw)
        if kind != sort:
            raise ValueError
        if sort == "created":
            value = datetime.fromisoformat(value).replace(tzinfo=None)
        else:
            value = float(value)
        return value, str(uuid.UUID(id_))
    except (binascii.Error, ValueError, TypeError, UnicodeDecodeError):
        raise InvalidCursor(f"not a cursor of this gallery sorted by {sort}") from None


def gallery_item(row: GenotypeRow) -> dict[str, Any]:
    """One gallery entry (JSON-able) of a stored genotype."""
    lineage = row.lineage or {}
    base = f"/v1/{row.kind}/{row.id}"
    return {"id": row.id, "kind": row.kind, "name": row.name, "fitness": row.fitness,
            "scores": lineage.get("scores", {}), "generation": row.generation,
            "job": row.job_id, "parents": lineage.get("parents", []),
            "operator": lineage.get("operator"), "thumbnail_url": f"{base}/thumbnail.png",
            "render_url": f"{base}/render.svg", "created_at": aware(row.created_at).isoformat()}


def gallery_query(store_or_db: Store | Database, *, kind: str | None = None,
                  job: str | None = None, generation: int | None = None,
                  sort: Sort = "fitness", limit: int = 24,
                  cursor: str | None = None) -> dict[str, Any]:
    """``{"data": [gallery items], "next": cursor or None}``.

    Raises :class:`~service.store.InvalidCursor` for a cursor of another sort or
    not ours (the API answers 422 naming ``cursor``).
    """
    db = store_or_db.db if isinstance(store_or_db, Store) else store_or_db
    limit = max(1, min(int(limit), MAX_GALLERY_PAGE))
    where = [GenotypeRow.job_id.is_not(None)]
    if kind is not None:
        where.append(GenotypeRow.kind == kind)
    if job is not None:
        where.append(GenotypeRow.job_id == str(job))
    if generation is not None:
        where.append(GenotypeRow.generation == generation)
    if sort == "fitness":
        # Evolved rows always have a fitness; nulls last keeps the order total anyway.
        key = GenotypeRow.fitness
        order = [key.desc().nulls_last(), GenotypeRow.id.desc()]
    else:
        key = GenotypeRow.created_at
        order = [key.desc(), GenotypeRow.id.desc()]
    if cursor is not None:
        value, after = _decode(cursor, sort)
        where.append(or_(key < value, and_(key == value, GenotypeRow.id < after)))
    with db.read() as s:
        rows = s.scalars(select(GenotypeRow).where(*where).order_by(*order)
                         .limit(limit + 1)).all()
    page = rows[:limit]
    nxt = None
    if len(rows) > limit:
        last = page[-1]
        value = last.fitness if sort == "fitness" else last.created_at.isoformat()
        nxt = _encode(sort, value, last.id)
    return {"data": [gallery_item(r) for r in page], "next": nxt}
