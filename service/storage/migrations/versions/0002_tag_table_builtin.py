"""Tags move to their own table (portable filtering); genotypes gain ``builtin``.

The tags of every existing row are copied from the JSON column into
``genotype_tags`` before the column is dropped.

Revision ID: 0002
Revises: 0001
Create Date: 2025-01-02
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None

_old = sa.table("genotypes", sa.column("id", sa.String(36)), sa.column("tags", sa.JSON()))
_tags = sa.table("genotype_tags", sa.column("genotype_id", sa.String(36)),
                 sa.column("tag", sa.String(64)))


def upgrade() -> None:
    op.create_table(
        "genotype_tags",
        sa.Column("genotype_id", sa.String(36),
                  sa.ForeignKey("genotypes.id", ondelete="CASCADE"), primary_key=True),
        sa.Column("tag", sa.String(64), primary_key=True),
    )
    op.create_index("ix_genotype_tags_tag", "genotype_tags", ["tag", "genotype_id"])
    bind = op.get_bind()
    rows = [
        {"genotype_id": gid, "tag": tag}
        for gid, tags in bind.execute(sa.select(_old.c.id, _old.c.tags))
        for tag in sorted(set(tags or []))
    ]
    if rows:
        op.bulk_insert(_tags, rows)
    with op.batch_alter_table("genotypes") as batch:
        batch.drop_column("tags")
        batch.add_column(sa.Column("builtin", sa.Boolean(), nullable=False,
                                   server_default=sa.false()))


def downgrade() -> None:
    with op.batch_alter_table("genotypes") as batch:
        batch.drop_column("builtin")
        batch.add_column(sa.Column("tags", sa.JSON(), nullable=False, server_default="[]"))
    bind = op.get_bind()
    by_id: dict[str, list[str]] = {}
    for gid, tag in bind.execute(sa.select(_tags.c.genotype_id, _tags.c.tag)):
        by_id.setdefault(gid, []).append(tag)
    for gid, tags in by_id.items():
        bind.execute(_old.update().where(_old.c.id == gid).values(tags=sorted(tags)))
    op.drop_index("ix_genotype_tags_tag", table_name="genotype_tags")
    op.drop_table("genotype_tags")
