"""Deleting or anonymising one participant's data on request, by recruitment id (audited).

The only deletions in the application.  *Delete* removes every row of the participant's
sessions and the participant; *anonymise* removes only the identity (the link to the
person), keeping the pseudonymous research data.  The audit entry records the request by
the SHA-256 of the external id, never the id itself.
"""

from __future__ import annotations

import hashlib
from typing import Any

from sqlalchemy import delete, select

from trustscout.services.errors import NotFound
from trustscout.store import repo
from trustscout.store.base import utcnow
from trustscout.store.database import Database
from trustscout.store.models import (
    Assignment,
    AuditLog,
    Consent,
    Encounter,
    Event,
    Identity,
    LearningUpdate,
    MissionRun,
    Participant,
    Question,
    Session,
    SessionToken,
    Step,
    SurveyResponse,
)

#: Children first, so foreign keys hold at every statement.
SESSION_TABLES = (LearningUpdate, Question, SurveyResponse, Event, Step, Consent, Encounter,
                  MissionRun, SessionToken, Assignment)


def _find(s: Any, slug: str, external_id: str) -> tuple[Any, Identity]:
    study = repo.study_by_slug(s, slug)
    if study is None:
        raise NotFound(f"no study {slug!r}")
    ident = s.scalar(select(Identity).where(Identity.study_id == study.id,
                                            Identity.external_id == external_id))
    if ident is None:
        raise NotFound(f"no participant with that external id in study {slug!r}")
    return study, ident


def delete_participant(db: Database, slug: str, external_id: str, actor: str) -> dict[str, Any]:
    with db.write() as s:
        study, ident = _find(s, slug, external_id)
        participant = s.get(Participant, ident.participant_id)
        assert participant is not None
        session_ids = list(s.scalars(select(Session.id).where(Session.participant_id == participant.id)))
        counts: dict[str, int] = {}
        for table in SESSION_TABLES:
            r = s.execute(delete(table).where(table.session_id.in_(session_ids)))  # type: ignore[attr-defined]
            counts[table.__tablename__] = int(r.rowcount or 0)  # type: ignore[attr-defined]
        s.execute(delete(Session).where(Session.id.in_(session_ids)))
        s.delete(ident)
        s.flush()
        s.delete(participant)
        summary = {"participant": participant.code, "sessions": len(session_ids), "rows": counts}
        s.add(AuditLog(at=utcnow(), actor=actor, action="participant.delete", target=study.slug,
                       details={**summary, "external_id_sha256": _h(external_id)}))
        return summary


def anonymise_participant(db: Database, slug: str, external_id: str, actor: str) -> dict[str, Any]:
    with db.write() as s:
        study, ident = _find(s, slug, external_id)
        participant = s.get(Participant, ident.participant_id)
        assert participant is not None
        s.delete(ident)
        participant.anonymised_at = utcnow()
        summary = {"participant": participant.code}
        s.add(AuditLog(at=utcnow(), actor=actor, action="participant.anonymise", target=study.slug,
                       details={**summary, "external_id_sha256": _h(external_id)}))
        return summary


def _h(value: str) -> str:
    return hashlib.sha256(value.encode("utf-8")).hexdigest()
