"""The tables: one for the genotypes of every kind, one for their tags.

A row of ``genotypes`` is a stored document of some kind (``designs`` today):
its genotype is JSON validated by that kind's schema before it is written.
Tags live in ``genotype_tags`` so that filtering by tag is plain, portable SQL.
Timestamps are naive UTC (``DateTime`` without a zone behaves the same on SQLite
and PostgreSQL); the store adds the zone on the way out.

The migrations in ``service/migrations`` build exactly these tables; a test
compares the two.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import JSON, Boolean, DateTime, ForeignKey, Index, Integer, String, false
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column

from schemas.api import MAX_NAME_LENGTH, MAX_TAG_LENGTH

__all__ = ["Base", "GenotypeRow", "TagRow"]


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


class TagRow(Base):
    """One tag of one genotype."""

    __tablename__ = "genotype_tags"
    __table_args__ = (Index("ix_genotype_tags_tag", "tag", "genotype_id"),)

    genotype_id: Mapped[str] = mapped_column(
        String(36), ForeignKey("genotypes.id", ondelete="CASCADE"), primary_key=True
    )
    tag: Mapped[str] = mapped_column(String(MAX_TAG_LENGTH), primary_key=True)
