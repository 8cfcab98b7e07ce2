"""Consent refusal stores no identifier; withdrawal; deletion and anonymisation, audited."""

from __future__ import annotations

import httpx
from sqlalchemy import inspect, select, text

from tests.support.driver import Player, follow
from trustscout.services import privacy
from trustscout.store.database import Database
from trustscout.store.models import AuditLog, Consent, Encounter, Identity, Participant, Session

DEMO_QUIZ = {"gear_cost": "Three minutes", "who_decides": "You"}


def _everywhere(db: Database, needle: str) -> list[str]:
    """Every table.column whose text contains ``needle`` (a brute-force scan of the database)."""
    hits = []
    with db.read() as s:
        conn = s.connection()
        for table in inspect(conn).get_table_names():
            if table == "alembic_version":
                continue
            for row in conn.execute(text(f'SELECT * FROM "{table}"')).mappings():
                for col, value in row.items():
                    if value is not None and needle in str(value):
                        hits.append(f"{table}.{col}")
    return hits


def test_declining_consent_stores_the_refusal_without_identifiers(client: httpx.Client, db_url: str) -> None:
    p = Player(client, params={"PROLIFIC_PID": "decliner-77", "STUDY_ID": "study-x", "SESSION_ID": "sess-y"})
    p.arrive()
    p.advance(follow)  # eligibility
    assert p.step["kind"] == "consent"
    r = p.submit({"accept": False})
    assert r.status_code == 200
    assert r.json()["step"]["kind"] == "declined"
    assert r.json()["step"]["completion_code"] == "DEMO-SCREEN"  # declined defaults to screened-out
    db = Database(db_url)
    try:
        assert _everywhere(db, "decliner-77") == []
        assert _everywhere(db, "sess-y") == []
        with db.read() as s:
            refusals = list(s.scalars(select(Consent).where(Consent.accepted.is_(False))))
    finally:
        db.dispose()
    assert len(refusals) >= 1


def test_withdrawing_mid_mission_ends_the_session_with_its_code(client: httpx.Client) -> None:
    p = Player(client, params={"label": "withdrawer"}, quiz_answers=DEMO_QUIZ)
    p.arrive()
    p.play(follow, until=lambda s: s["kind"] == "encounter")
    r = client.post("/api/v1/session/withdraw", headers=p.headers)
    assert r.status_code == 200
    step = r.json()["step"]
    assert step["kind"] == "withdrawn" and step["completion_code"] == "DEMO-WITHDRAWN"
    assert client.post("/api/v1/session/withdraw", headers=p.headers).json()["step"] == step
    assert p.refresh() == step
    assert p.submit({"choice": "gear"}, step={"seq": step["seq"], "kind": "encounter"}).status_code == 409


def test_a_researcher_deletes_or_anonymises_a_participant_by_external_id(client: httpx.Client, db_url: str) -> None:
    keep = Player(client, params={"PROLIFIC_PID": "to-anonymise"}, quiz_answers=DEMO_QUIZ)
    keep.arrive()
    keep.play(follow, until=lambda s: s["kind"] == "outcome")
    gone = Player(client, params={"PROLIFIC_PID": "to-delete"}, quiz_answers=DEMO_QUIZ)
    gone.arrive()
    gone.play(follow, until=lambda s: s["kind"] == "outcome")
    db = Database(db_url)
    try:
        with db.read() as s:
            gone_pid = s.scalar(select(Identity.participant_id).where(Identity.external_id == "to-delete"))
            keep_pid = s.scalar(select(Identity.participant_id).where(Identity.external_id == "to-anonymise"))
            gone_sid = s.scalar(select(Session.id).where(Session.participant_id == gone_pid))
        summary = privacy.delete_participant(db, "demo", "to-delete", actor="ethics@example.org")
        assert summary["sessions"] == 1 and summary["rows"]["encounter"] == 1
        privacy.anonymise_participant(db, "demo", "to-anonymise", actor="ethics@example.org")
        assert _everywhere(db, "to-delete") == [] and _everywhere(db, "to-anonymise") == []
        with db.read() as s:
            assert s.get(Participant, gone_pid) is None
            assert s.scalar(select(Encounter).where(Encounter.session_id == gone_sid)) is None
            kept = s.get(Participant, keep_pid)
            assert kept is not None and kept.anonymised_at is not None
            assert s.scalar(select(Encounter).join(Session, Session.id == Encounter.session_id)
                            .where(Session.participant_id == keep_pid)) is not None
            actions = [a.action for a in s.scalars(select(AuditLog).where(AuditLog.actor == "ethics@example.org"))]
    finally:
        db.dispose()
    assert actions == ["participant.delete", "participant.anonymise"]
    # the deleted participant's token now opens nothing
    assert client.get("/api/v1/session", headers=gone.headers).status_code == 404
