"""privacy: keyed identity hashes; label identities are tags; ids may be cleared

``identity.external_id`` becomes nullable (a declined consent keeps only the keyed hashes),
``id_key`` / ``attempt_key`` hold HMACs of the recruitment id and of the attempt credential
(Prolific SESSION_ID, MTurk assignmentId), and the unique (study, platform, external_id)
constraint gives way to a plain index, so several participants may share a ``label``.
Uniqueness of a Prolific/MTurk person is kept by the unique (study, platform, id_key) index.
Rows written before this revision have no keys; they are filled in at their next arrival.

Revision ID: 0004
Revises: 0002
"""
from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = '0004'
down_revision: str | None = '0003'
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table('identity', schema=None) as batch_op:
        batch_op.add_column(sa.Column('id_key', sa.String(length=64), nullable=True))
        batch_op.add_column(sa.Column('attempt_key', sa.String(length=64), nullable=True))
        batch_op.alter_column('external_id', existing_type=sa.String(length=200), nullable=True)
        batch_op.drop_constraint('uq_identity_study_id_platform_external_id', type_='unique')
        batch_op.create_index('ix_identity_study_id_platform_external_id',
                              ['study_id', 'platform', 'external_id'], unique=False)
        batch_op.create_index('uq_identity_study_id_platform_id_key',
                              ['study_id', 'platform', 'id_key'], unique=True)


def downgrade() -> None:
    # Rows without a plain id (declined records) and shared labels cannot go back.
    op.execute("DELETE FROM identity WHERE external_id IS NULL")
    with op.batch_alter_table('identity', schema=None) as batch_op:
        batch_op.drop_index('uq_identity_study_id_platform_id_key')
        batch_op.drop_index('ix_identity_study_id_platform_external_id')
        batch_op.alter_column('external_id', existing_type=sa.String(length=200), nullable=False)
        batch_op.create_unique_constraint('uq_identity_study_id_platform_external_id',
                                          ['study_id', 'platform', 'external_id'])
        batch_op.drop_column('attempt_key')
        batch_op.drop_column('id_key')
