"""``store.fast_flush`` writes what the ORM's flush would write, and ``Database.optimistic``
holds the SQLite write lock for every write, including those made only at commit."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import select, text
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session as OrmSession
from sqlalchemy.orm.exc import StaleDataError

from tests.support.databases import KINDS, fresh_database
from trustscout.store import fast_flush
from trustscout.store.database import Database
from trustscout.store.models import AuditLog, MissionRun, Participant, Session, Study, StudyVersion

WHEN = datetime(2026, 12, 17, 3, 4, 5, 678901, tzinfo=UTC)


@pytest.fixture(params=KINDS)
def db(request: pytest.FixtureRequest, tmp_path: Path) -> Any:
    if request.param == "postgres":
        request.applymarker(pytest.mark.postgres)
    with fresh_database(request.param, tmp_path) as url:
        d = Database(url)
        try:
            yield d
        finally:
            d.dispose()


def _raw(db: Database, table: str) -> list[dict[str, Any]]:
    """Rows as the database holds them (SQLite: the stored text of JSON and datetimes)."""
    with db.engine.connect() as c:
        return [dict(r._mapping) for r in c.exec_driver_sql(f"SELECT * FROM {table} ORDER BY id")]


#: Columns that differ between two equal graphs: ids, unique labels, creation times.
APART = {"id", "slug", "code", "content_hash", "created_at", "study_id", "participant_id", "study_version_id", "session_id"}


def _graph(s: OrmSession, tag: str) -> None:
    """A study, a participant, a session and a mission run, some columns left to defaults."""
    study = Study(slug=f"s-{tag}", title="T ü — 𝔘")
    s.add(study)
    fast_flush.flush(s)
    s.flush()
    v = StudyVersion(study_id=study.id, number=1, content_hash=tag * 64, config_text="x",
                     config_json={"a": 1}, world_seed=3)
    p = Participant(study_id=study.id, code=f"c-{tag}")
    s.add_all([v, p])
    fast_flush.flush(s)
    s.flush()
    sess = Session(participant_id=p.id, study_id=study.id, study_version_id=v.id, world_seed=2**40, phase="consent",
                   robot_seed=7, started_at=WHEN, last_activity_at=WHEN,
                   position={"phase": "consent", "n": 1.5}, current_step={"kind": "consent"})
    s.add(sess)
    fast_flush.flush(s)
    s.add(MissionRun(session_id=sess.id, mission_index=0, mission_id="m", practice=True, levels={"a": "b"},
                     robot_seed=9, robot_state={"x": [1, 2.25, None]}, start_digest="d" * 64, started_at=WHEN))
    s.add(AuditLog(actor="a@b.c", action="x", at=WHEN))


def _orm_only(db: Database, tag: str) -> None:
    with OrmSession(db.engine) as s, s.begin():  # the plain ORM: no fast path
        _graph(s, tag)


def test_rows_written_are_the_rows_the_orm_writes(db: Database) -> None:
    _orm_only(db, "a")
    with db.write() as s:
        _graph(s, "b")
    for table in ("study", "study_version", "participant", "session", "mission_run", "audit_log"):
        orm, fast = _raw(db, table)
        assert {k: v for k, v in orm.items() if k not in APART} == {k: v for k, v in fast.items() if k not in APART}
        assert fast["id"] is not None


def test_written_objects_are_clean_and_later_changes_are_written(db: Database) -> None:
    with db.write() as s:
        _graph(s, "c")
        fast_flush.flush(s)
        run = s.scalar(select(MissionRun))
        sess = s.scalar(select(Session))
        assert run is not None and sess is not None
        assert not s.new and not s.dirty  # nothing left for the ORM's flush
        run.visited = [*run.visited, 3]
        run.minutes = run.minutes + 2.5
        sess.seq += 1
        sess.flags = {"k": "ü"}
    with db.read() as s:
        run = s.scalar(select(MissionRun))
        sess = s.scalar(select(Session))
        assert (run.visited, run.minutes, run.health_lost) == ([3], 2.5, 0.0)
        assert (sess.seq, sess.flags, sess.status) == (2, {"k": "ü"}, "in_progress")
        assert sess.current_step == {"kind": "consent"}  # a deferred column loads as before


def test_a_database_error_is_sqlalchemys_and_nothing_is_kept(db: Database) -> None:
    with db.write() as s:
        s.add(Study(slug="dup", title="one"))
    with pytest.raises(IntegrityError), db.write() as s:
        s.add(Study(slug="other", title="two"))
        s.add(Study(slug="dup", title="three"))
    assert [r["slug"] for r in _raw(db, "study")] == ["dup"]


def test_an_update_of_a_row_deleted_meanwhile_is_stale(db: Database) -> None:
    with db.write() as s:
        s.add(AuditLog(actor="a", action="b"))
    with pytest.raises(StaleDataError), db.write() as s:
        row = s.scalar(select(AuditLog))
        assert row is not None
        s.execute(text("DELETE FROM audit_log"))
        row.action = "changed"


def test_a_write_made_only_at_commit_takes_the_lock_after_another_worker_wrote(tmp_path: Path) -> None:
    """Regression: an optimistic transaction whose only writes were left to commit wrote
    them in its read transaction; once another worker had committed since its first read,
    SQLite refused at once ("database is locked") and a participant's question was a 503."""
    with fresh_database("sqlite", tmp_path) as url:
        mine, other = Database(url), Database(url)  # two worker processes' databases
        try:
            with mine.write() as s:
                s.add(Study(slug="s", title="t"))
                s.add(AuditLog(actor="a", action="first"))
            with mine.optimistic() as s:
                study = s.scalar(select(Study))  # the read transaction's snapshot starts here
                assert study is not None
                with other.write() as o:
                    o.add(AuditLog(actor="b", action="meanwhile"))
                study.title = "changed at commit"
                s.add(AuditLog(actor="a", action="at commit"))
                log = s.scalar(select(AuditLog).where(AuditLog.action == "first"))
                assert log is not None
                s.delete(log)  # left to the ORM's own flush: also under the lock
            assert [r["action"] for r in _raw(mine, "audit_log")] == ["meanwhile", "at commit"]
            assert _raw(mine, "study")[0]["title"] == "changed at commit"
        finally:
            mine.dispose()
            other.dispose()
