"""Queries for study roles (who holds which role in which study) and site admins."""

from __future__ import annotations

from sqlalchemy import func, select
from sqlalchemy.orm import Session as Db

from trustscout.store.models import Researcher, Study, StudyRole


def role_of(db: Db, study_id: int, researcher_id: int) -> StudyRole | None:
    return db.scalar(select(StudyRole).where(StudyRole.study_id == study_id,
                                             StudyRole.researcher_id == researcher_id))


def roles_of_researcher(db: Db, researcher_id: int) -> dict[int, str]:
    """study id → role."""
    return dict(db.execute(select(StudyRole.study_id, StudyRole.role)
                           .where(StudyRole.researcher_id == researcher_id)).tuples().all())


def members(db: Db, study_id: int) -> list[tuple[StudyRole, Researcher]]:
    rows = db.execute(
        select(StudyRole, Researcher).join(Researcher, Researcher.id == StudyRole.researcher_id)
        .where(StudyRole.study_id == study_id).order_by(StudyRole.role, func.lower(Researcher.email))
    ).tuples().all()
    return list(rows)


def all_roles(db: Db) -> list[tuple[str, str, str]]:
    """(study slug, researcher email, role) for every grant."""
    rows = db.execute(
        select(Study.slug, Researcher.email, StudyRole.role)
        .join(Study, Study.id == StudyRole.study_id).join(Researcher, Researcher.id == StudyRole.researcher_id)
        .order_by(Study.slug, StudyRole.role, Researcher.email)
    ).tuples().all()
    return list(rows)


def owner_count(db: Db, study_id: int) -> int:
    return int(db.scalar(select(func.count(StudyRole.id))
                         .where(StudyRole.study_id == study_id, StudyRole.role == "owner")) or 0)


def researcher_count(db: Db) -> int:
    return int(db.scalar(select(func.count(Researcher.id))) or 0)


def study_ids(db: Db) -> dict[str, int]:
    """slug → study id."""
    return dict(db.execute(select(Study.slug, Study.id)).tuples().all())


def admin_emails(db: Db) -> list[str]:
    return list(db.scalars(select(Researcher.email).where(Researcher.is_admin.is_(True)).order_by(Researcher.email)))
