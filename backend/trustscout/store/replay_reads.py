"""What ``trustscout replay`` looks up besides a session's own rows: sessions by participant code."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session as Db

from trustscout.store.models import Participant, Question, Session


def session_ids_of_code(db: Db, code: str) -> list[int]:
    """The sessions of the participant with this pseudonymous code, oldest first."""
    return list(db.scalars(select(Session.id).join(Participant, Participant.id == Session.participant_id)
                           .where(Participant.code == code).order_by(Session.id)))


def answers_by_encounter(db: Db, session_id: int) -> dict[int, list[tuple[str, str]]]:
    """The on-demand answers a session's participant read, per encounter id, as asked."""
    out: dict[int, list[tuple[str, str]]] = {}
    rows = db.execute(select(Question.encounter_id, Question.template_id, Question.answer)
                      .where(Question.session_id == session_id).order_by(Question.id))
    for enc_id, template_id, answer in rows:
        out.setdefault(int(enc_id), []).append((str(template_id), str(answer)))
    return out
