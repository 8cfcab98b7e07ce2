"""study_role and researcher.is_admin: who may see and manage which study

Existing databases keep working: the earliest researcher account becomes site admin (until
now every account saw every study, so somebody must still be able to), and the researcher
who first loaded a study in the console (the actor of its first ``study.load`` audit entry,
when that is a researcher's email) becomes its owner.

Revision ID: 0003
Revises: 0002
"""
from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = '0003'
down_revision: str | None = '0002'
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table('researcher', schema=None) as batch_op:
        batch_op.add_column(sa.Column('is_admin', sa.Boolean(), nullable=False, server_default=sa.false()))
    with op.batch_alter_table('researcher', schema=None) as batch_op:
        batch_op.alter_column('is_admin', server_default=None)
    op.create_table(
        'study_role',
        sa.Column('id', sa.Integer(), nullable=False),
        sa.Column('study_id', sa.Integer(), nullable=False),
        sa.Column('researcher_id', sa.Integer(), nullable=False),
        sa.Column('role', sa.String(length=16), nullable=False),
        sa.Column('granted_by', sa.String(length=320), nullable=False),
        sa.Column('granted_at', sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(['researcher_id'], ['researcher.id'],
                                name=op.f('fk_study_role_researcher_id_researcher')),
        sa.ForeignKeyConstraint(['study_id'], ['study.id'], name=op.f('fk_study_role_study_id_study')),
        sa.PrimaryKeyConstraint('id', name=op.f('pk_study_role')),
        sa.UniqueConstraint('study_id', 'researcher_id', name=op.f('uq_study_role_study_id_researcher_id')),
    )
    with op.batch_alter_table('study_role', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_study_role_researcher_id'), ['researcher_id'], unique=False)
        batch_op.create_index(batch_op.f('ix_study_role_study_id'), ['study_id'], unique=False)
    _backfill()


def _backfill() -> None:
    conn = op.get_bind()
    researcher = sa.table('researcher', sa.column('id', sa.Integer), sa.column('email', sa.String),
                          sa.column('is_admin', sa.Boolean))
    study = sa.table('study', sa.column('id', sa.Integer), sa.column('slug', sa.String))
    audit = sa.table('audit_log', sa.column('id', sa.Integer), sa.column('actor', sa.String),
                     sa.column('action', sa.String), sa.column('target', sa.String),
                     sa.column('at', sa.DateTime(timezone=True)))
    role = sa.table('study_role', sa.column('study_id', sa.Integer), sa.column('researcher_id', sa.Integer),
                    sa.column('role', sa.String), sa.column('granted_by', sa.String),
                    sa.column('granted_at', sa.DateTime(timezone=True)))
    first = conn.execute(sa.select(sa.func.min(researcher.c.id))).scalar()
    if first is None:
        return
    conn.execute(researcher.update().where(researcher.c.id == first).values(is_admin=True))
    emails = {str(e).lower(): int(i) for i, e in conn.execute(sa.select(researcher.c.id, researcher.c.email))}
    for study_id, slug in conn.execute(sa.select(study.c.id, study.c.slug)).all():
        row = conn.execute(
            sa.select(audit.c.actor, audit.c.at)
            .where(audit.c.action == 'study.load', audit.c.target == slug)
            .order_by(audit.c.id).limit(1)
        ).first()
        if row is not None and str(row[0]).lower() in emails:
            conn.execute(role.insert().values(study_id=study_id, researcher_id=emails[str(row[0]).lower()],
                                              role='owner', granted_by='migration 0003', granted_at=row[1]))


def downgrade() -> None:
    with op.batch_alter_table('study_role', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_study_role_study_id'))
        batch_op.drop_index(batch_op.f('ix_study_role_researcher_id'))
    op.drop_table('study_role')
    with op.batch_alter_table('researcher', schema=None) as batch_op:
        batch_op.drop_column('is_admin')
