"""The gallery: stored genotypes, best (or newest) first.

:func:`gallery_query` is the one query behind ``GET /v1/gallery`` and the HTML
gallery page: filters by kind, job, generation and — within a job — its current
population; sorts by fitness (descending, ties by id) or creation time (newest
first), and pages by keyset — the cursor is the position after the last item, so
pages never skip or repeat while new individuals arrive. Genotypes stored by
hand (or built in) have no fitness: they sort after every evolved one.
"""

from __future__ import annotations

import uuid
from typing import Any, Literal

from sqlalchemy import SQLColumnExpression, and_, func, or_, select

from service.jobs.store import population_ids
from service.storage.models import GenotypeRow, JobRow
from service.storage.store import Store, aware, pack_cursor, stored_time, unpack_cursor

__all__ = ["MAX_GALLERY_PAGE", "gallery_item", "gallery_query"]

MAX_GALLERY_PAGE = 100
#: Thumbnail width (px) offered for high-density screens, beside the plain thumbnail.
HIGH_DENSITY_PX = 512
#: The fitness key of genotypes without one (below every score in (0, 1]).
NO_FITNESS = -1.0
Sort = Literal["fitness", "created"]


def _decode(cursor: str, sort: str) -> tuple[Any, str]:
    def parse(of: str, value: Any, id_: str) -> tuple[Any, str]:
        if of != sort:
            raise ValueError
        return (stored_time(value) if sort == "created" else float(value)), str(uuid.UUID(id_))

    return unpack_cursor(cursor, parse, f"not a cursor of this gallery sorted by {sort}")


def gallery_item(row: GenotypeRow) -> dict[str, Any]:
    """One gallery entry (JSON-able) of a stored genotype."""
    lineage = row.lineage or {}
    base = f"/v1/{row.kind}/{row.id}"
    return {"id": row.id, "kind": row.kind, "name": row.name, "fitness": row.fitness,
            "scores": lineage.get("scores", {}), "generation": row.generation,
            "job_id": row.job_id, "parents": lineage.get("parents", []),
            "operator": lineage.get("operator"), "thumbnail_url": f"{base}/thumbnail.png",
            "thumbnail_2x_url": f"{base}/render.png?size={HIGH_DENSITY_PX}",
            "render_url": f"{base}/render.svg", "created_at": aware(row.created_at).isoformat()}


def gallery_query(store: Store, *, kind: str | None = None,
                  job: str | None = None, generation: int | None = None,
                  current: bool = False, sort: Sort = "fitness", limit: int = 24,
                  cursor: str | None = None) -> dict[str, Any]:
    """``{"data": [gallery items], "count": all that match, "next": cursor or None}``.

    ``current`` (with ``job``) keeps only the job's current population — what a
    designer may pick parents from. ``count`` counts every genotype the filters
    match, not only this page's (as a listing of documents does).

    Raises :class:`~service.storage.store.InvalidCursor` for a cursor of another sort or
    not ours (the API answers 422 naming ``cursor``).
    """
    limit = max(1, min(int(limit), MAX_GALLERY_PAGE))
    where = []
    if kind is not None:
        where.append(GenotypeRow.kind == kind)
    if job is not None:
        where.append(GenotypeRow.job_id == str(job))
    if generation is not None:
        where.append(GenotypeRow.generation == generation)
    # A total order over rows with and without a fitness, so keyset paging holds.
    key: SQLColumnExpression[Any] = (func.coalesce(GenotypeRow.fitness, NO_FITNESS)
                               if sort == "fitness" else GenotypeRow.created_at)
    order = [key.desc(), GenotypeRow.id.desc()]
    after_cursor = []
    if cursor is not None:
        value, after = _decode(cursor, sort)
        after_cursor.append(or_(key < value, and_(key == value, GenotypeRow.id < after)))
    with store.db.read() as s:
        if current and job is not None:  # none for an unknown job or one not started
            row = s.get(JobRow, str(job))
            ids = population_ids(row.checkpoint, row.key_ids) if row is not None else None
            where.append(GenotypeRow.id.in_(ids or []))
        count = s.scalar(select(func.count()).select_from(GenotypeRow).where(*where)) or 0
        rows = s.scalars(select(GenotypeRow).where(*where, *after_cursor).order_by(*order)
                         .limit(limit + 1)).all()
    page = rows[:limit]
    nxt = None
    if len(rows) > limit:
        last = page[-1]
        value = ((NO_FITNESS if last.fitness is None else last.fitness) if sort == "fitness"
                 else last.created_at.isoformat())
        nxt = pack_cursor(sort, value, last.id)
    return {"data": [gallery_item(r) for r in page], "count": count, "next": nxt}
