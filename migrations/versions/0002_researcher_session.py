"""researcher_session: server-side console sessions

Revision ID: 0002
Revises: 0001
"""
from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = '0002'
down_revision: str | None = '0001'
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        'researcher_session',
        sa.Column('id', sa.Integer(), nullable=False),
        sa.Column('researcher_id', sa.Integer(), nullable=False),
        sa.Column('token_hash', sa.String(length=64), nullable=False),
        sa.Column('csrf_token', sa.String(length=64), nullable=False),
        sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
        sa.Column('expires_at', sa.DateTime(timezone=True), nullable=False),
        sa.Column('revoked_at', sa.DateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(['researcher_id'], ['researcher.id'],
                                name=op.f('fk_researcher_session_researcher_id_researcher')),
        sa.PrimaryKeyConstraint('id', name=op.f('pk_researcher_session')),
        sa.UniqueConstraint('token_hash', name=op.f('uq_researcher_session_token_hash')),
    )
    with op.batch_alter_table('researcher_session', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_researcher_session_researcher_id'), ['researcher_id'], unique=False)


def downgrade() -> None:
    with op.batch_alter_table('researcher_session', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_researcher_session_researcher_id'))
    op.drop_table('researcher_session')
