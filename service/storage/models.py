"""The tables: one for the genotypes of every kind, one for their tags.

A row of ``genotypes`` is a stored document of some kind (``designs`` today):
its genotype is JSON validated by that kind's schema before it is written.
Tags live in ``genotype_tags`` so that filtering by tag is plain, portable SQL.
Genotypes bred by an evolution job carry ``job_id``, ``generation``, ``fitness``
and ``lineage`` (null on everything else); ``jobs`` holds the jobs themselves:
spec, status, progress, the engine's checkpoint and the worker's lease.
Timestamps are naive UTC (``DateTime`` without a zone behaves the same on SQLite
and PostgreSQL); the store adds the zone on the way out.

The migrations in ``service/migrations`` build exactly these tables; a test
compares the two.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import (
    JSON,
    Boolean,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    false,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column

from schemas.api import MAX_NAME_LENGTH, MAX_TAG_LENGTH

__all__ = ["Base", "GenotypeRow", "JobRow", "TagRow"]


class Base(DeclarativeBase):
    """Declarative base of the service's tables."""


class GenotypeRow(Base):
    """A stored genotype of any kind."""

    __tablename__ = "genotypes"
    __table_args__ = (Index("ix_genotypes_kind_created", "kind", "created_at", "id"),)

    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    name: Mapped[str] = mapped_column(String(MAX_NAME_LENGTH))
    genotype: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(DateTime())
    updated_at: Mapped[datetime] = mapped_column(DateTime())
    version: Mapped[int] = mapped_column(Integer)
    builtin: Mapped[bool] = mapped_column(Boolean, server_default=false())
    # Set on the individuals an evolution job keeps (see service/job_store.py).
    job_id: Mapped[str | None] = mapped_column(String(36), index=True)
    generation: Mapped[int | None] = mapped_column(Integer)
    fitness: Mapped[float | None] = mapped_column(Float)
    #: {"key", "parents": [genotype ids], "operator", "scores": {term: score}, "costs"}
    lineage: Mapped[dict[str, Any] | None] = mapped_column(JSON)


class TagRow(Base):
    """One tag of one genotype."""

    __tablename__ = "genotype_tags"
    __table_args__ = (Index("ix_genotype_tags_tag", "tag", "genotype_id"),)

    genotype_id: Mapped[str] = mapped_column(
        String(36), ForeignKey("genotypes.id", ondelete="CASCADE"), primary_key=True
    )
    tag: Mapped[str] = mapped_column(String(MAX_TAG_LENGTH), primary_key=True)


class JobRow(Base):
    """An evolution job: its spec, where it is, and what a worker needs to resume it.

    ``status`` is queued → running → succeeded | failed | cancelled. An interactive
    job waiting for the designer's choice is ``running`` with ``awaiting_choice``
    and no owner. ``checkpoint`` is the engine's run state after the last stored
    generation (JSON), ``key_ids`` maps the run's record keys to the genotype ids
    they were stored under. ``owner`` is the token of the worker holding the job,
    ``owner_pid``/``owner_host`` the server that started it, ``worker_pid`` the
worker process and ``lease_until``
    when its claim lapses unless renewed.
    """

    __tablename__ = "jobs"
    __table_args__ = (
        Index("ix_jobs_created", "created_at", "id"),
        Index("ix_jobs_status", "status", "created_at"),
    )

    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    name: Mapped[str | None] = mapped_column(String(MAX_NAME_LENGTH))
    spec: Mapped[dict[str, Any]] = mapped_column(JSON)
    #: The initial documents, resolved (references inline) when the job was accepted.
    initial_docs: Mapped[list[Any]] = mapped_column(JSON)
    status: Mapped[str] = mapped_column(String(16))
    progress: Mapped[dict[str, Any]] = mapped_column(JSON)
    result: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    checkpoint: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    key_ids: Mapped[dict[str, str]] = mapped_column(JSON)
    idempotency_key: Mapped[str | None] = mapped_column(String(255), unique=True)
    spec_hash: Mapped[str] = mapped_column(String(64))
    awaiting_choice: Mapped[bool] = mapped_column(Boolean, server_default=false())
    choice: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    cancel_requested: Mapped[bool] = mapped_column(Boolean, server_default=false())
    error: Mapped[str | None] = mapped_column(Text)
    owner: Mapped[str | None] = mapped_column(String(64))
    owner_pid: Mapped[int | None] = mapped_column(Integer)
    owner_host: Mapped[str | None] = mapped_column(String(255))
    worker_pid: Mapped[int | None] = mapped_column(Integer)
    lease_until: Mapped[datetime | None] = mapped_column(DateTime())
    attempts: Mapped[int] = mapped_column(Integer, server_default="0")
    created_at: Mapped[datetime] = mapped_column(DateTime())
    updated_at: Mapped[datetime] = mapped_column(DateTime())
    started_at: Mapped[datetime | None] = mapped_column(DateTime())
    finished_at: Mapped[datetime | None] = mapped_column(DateTime())
    #: The engine's seconds per phase (evaluation, variation, selection) and the store's.
    timings: Mapped[dict[str, Any]] = mapped_column(JSON)
