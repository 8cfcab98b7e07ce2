"""Queries behind the console pages: counts per condition, the live monitor, one timeline."""

from __future__ import annotations

from typing import Any

from sqlalchemy import func, select
from sqlalchemy.orm import Session as Db

from trustscout.store.models import (
    Condition,
    Encounter,
    Event,
    Identity,
    LearningUpdate,
    Participant,
    Question,
    Session,
    Study,
    StudyVersion,
    SurveyResponse,
)


def studies(db: Db) -> list[dict[str, Any]]:
    counts = dict(db.execute(
        select(Session.study_id, func.count(Session.id))
        .where(Session.test.is_(False), Session.simulated.is_(False))
        .group_by(Session.study_id)
    ).all())
    out = []
    for st, number in db.execute(
        select(Study, StudyVersion.number).outerjoin(StudyVersion, StudyVersion.id == Study.active_version_id)
        .order_by(Study.slug)
    ):
        out.append({"slug": st.slug, "title": st.title, "status": st.status, "version": number,
                    "sessions": int(counts.get(st.id, 0))})
    return out


def status_counts(db: Db, study_id: int) -> list[dict[str, Any]]:
    """(cell id, kind, status, n) over the study's sessions; kind = real | test | simulated."""
    q = (
        select(Condition.cell_id, Session.test, Session.simulated, Session.status, func.count(Session.id))
        .select_from(Session).outerjoin(Condition, Condition.id == Session.condition_id)
        .where(Session.study_id == study_id)
        .group_by(Condition.cell_id, Session.test, Session.simulated, Session.status)
    )
    return [{"cell": c, "kind": "test" if t else "simulated" if sim else "real", "status": st, "n": int(n)}
            for c, t, sim, st, n in db.execute(q)]


def live_sessions(db: Db, study_id: int, limit: int = 500) -> list[dict[str, Any]]:
    q = (
        select(Session.id, Participant.code, Condition.cell_id, Session.phase, Session.seq,
               Session.current_step, Session.last_activity_at, Session.started_at, Session.test,
               Session.simulated)
        .join(Participant, Participant.id == Session.participant_id)
        .outerjoin(Condition, Condition.id == Session.condition_id)
        .where(Session.study_id == study_id, Session.status == "in_progress")
        .order_by(Session.last_activity_at.desc()).limit(limit)
    )
    out = []
    for sid, code, cell, phase, seq, step, last, started, test, sim in db.execute(q):
        step = step or {}
        mission = step.get("mission") or {}
        building = step.get("building") or {}
        out.append({
            "session_id": sid, "code": code, "condition": cell, "phase": phase, "seq": seq,
            "kind": step.get("kind"), "mission": mission.get("name"), "building": building.get("index"),
            "last_activity_at": last, "started_at": started, "test": test, "simulated": sim,
        })
    return out


def participants(db: Db, study_id: int, limit: int = 1000) -> list[dict[str, Any]]:
    q = (
        select(Participant.code, Session.status, Condition.cell_id, Session.started_at, Session.test,
               Session.simulated)
        .join(Session, Session.participant_id == Participant.id)
        .outerjoin(Condition, Condition.id == Session.condition_id)
        .where(Participant.study_id == study_id)
        .order_by(Session.started_at.desc()).limit(limit)
    )
    return [{"code": c, "status": st, "condition": cell, "started_at": at, "test": t, "simulated": sim}
            for c, st, cell, at, t, sim in db.execute(q)]


def participant(db: Db, study_id: int, code: str) -> tuple[Participant, list[Session]] | None:
    p = db.scalar(select(Participant).where(Participant.study_id == study_id, Participant.code == code))
    if p is None:
        return None
    sessions = list(db.scalars(select(Session).where(Session.participant_id == p.id).order_by(Session.id)))
    return p, sessions


def external_id(db: Db, participant_id: int) -> str | None:
    return db.scalar(select(Identity.external_id).where(Identity.participant_id == participant_id))


def timeline(db: Db, session_id: int) -> dict[str, list[Any]]:
    def rows(model: Any, *order: Any) -> list[Any]:
        return list(db.scalars(select(model).where(model.session_id == session_id).order_by(*order)))

    return {
        "encounters": rows(Encounter, Encounter.trial_index),
        "answers": rows(SurveyResponse, SurveyResponse.seq, SurveyResponse.shown_position),
        "questions": rows(Question, Question.id),
        "updates": rows(LearningUpdate, LearningUpdate.id),
        "events": rows(Event, Event.id),
    }


def condition_of(db: Db, session: Session) -> Condition | None:
    return db.get(Condition, session.condition_id) if session.condition_id is not None else None


def flagged_conditions(db: Db, study_id: int) -> dict[str, str]:
    """Label → cell id of the latest simulated or test session that arrived with that label
    (``?label=`` tags); sessions of real participants are never read."""
    rows = db.execute(
        select(Identity.external_id, Condition.cell_id)
        .join(Session, Session.participant_id == Identity.participant_id)
        .join(Condition, Condition.id == Session.condition_id)
        .where(Identity.study_id == study_id, Identity.platform == "label",
               Identity.external_id.is_not(None),
               (Session.simulated.is_(True)) | (Session.test.is_(True)))
        .order_by(Session.id)
    )
    return {str(label): str(cell) for label, cell in rows}
