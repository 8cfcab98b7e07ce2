"""``Database.optimistic`` on SQLite: reads run without the write lock, the first write takes
it and re-checks the guarded rows; a row another writer moved in between aborts the whole
transaction with nothing written.  On PostgreSQL it is a plain write transaction."""

from __future__ import annotations

import fcntl
import os
import threading
from pathlib import Path

import pytest
from sqlalchemy import text

from tests.support.databases import fresh_database
from trustscout.store.database import Database, RowMoved

GUARD = "SELECT v FROM t WHERE id = ?"


@pytest.fixture()
def db(tmp_path: Path) -> Database:
    d = Database(f"sqlite:///{tmp_path / 'o.db'}")
    with d.write() as s:
        s.execute(text("CREATE TABLE t (id INTEGER PRIMARY KEY, v INTEGER)"))
        s.execute(text("INSERT INTO t VALUES (1, 0), (2, 0)"))
    return d


def _value(db: Database, row: int) -> int:
    with db.read() as s:
        return int(s.scalar(text("SELECT v FROM t WHERE id = :id"), {"id": row}))


def _lock_is_free(tmp_path: Path) -> bool:
    fd = os.open(tmp_path / "o.db.writelock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    finally:
        os.close(fd)
    return True


def test_reads_run_without_the_lock_and_the_first_write_takes_it(db: Database, tmp_path: Path) -> None:
    with db.optimistic() as s:
        db.guard(s, GUARD, (1,))
        assert s.scalar(text("SELECT v FROM t WHERE id = 1")) == 0
        seen_free = threading.Thread(target=lambda: held.append(_lock_is_free(tmp_path)))
        held: list[bool] = []
        seen_free.start()
        seen_free.join()
        s.execute(text("UPDATE t SET v = v + 1 WHERE id = 1"))
        other: list[bool] = []
        t = threading.Thread(target=lambda: other.append(_lock_is_free(tmp_path)))
        t.start()
        t.join()
    assert held == [True]  # another process could write while this one only read
    assert other == [False]  # from the first write on, the lock is held until commit
    assert _value(db, 1) == 1
    assert _lock_is_free(tmp_path)


def test_a_guarded_row_moved_meanwhile_aborts_with_nothing_written(db: Database) -> None:
    with pytest.raises(RowMoved), db.optimistic() as s:
        db.guard(s, GUARD, (1,))
        assert s.scalar(text("SELECT v FROM t WHERE id = 2")) == 0
        with db.write() as other:  # another request commits while this one reads
            other.execute(text("UPDATE t SET v = 5 WHERE id = 1"))
        s.execute(text("UPDATE t SET v = 99 WHERE id = 2"))
    assert _value(db, 1) == 5
    assert _value(db, 2) == 0
    with db.optimistic() as s:  # the connection is clean for the next request
        db.guard(s, GUARD, (1,))
        s.execute(text("UPDATE t SET v = 7 WHERE id = 2"))
    assert _value(db, 2) == 7


def test_an_unguarded_change_elsewhere_does_not_abort(db: Database) -> None:
    with db.optimistic() as s:
        db.guard(s, GUARD, (1,))
        with db.write() as other:
            other.execute(text("UPDATE t SET v = 3 WHERE id = 2"))
        s.execute(text("UPDATE t SET v = 4 WHERE id = 1"))
    assert (_value(db, 1), _value(db, 2)) == (4, 3)


@pytest.mark.postgres
def test_on_postgres_it_is_a_write_transaction(tmp_path: Path) -> None:
    with fresh_database("postgres", tmp_path, migrated=False) as url:
        d = Database(url)
        try:
            with d.write() as s:
                s.execute(text("CREATE TABLE t (id INTEGER PRIMARY KEY, v INTEGER)"))
                s.execute(text("INSERT INTO t VALUES (1, 0)"))
            with d.optimistic() as s:
                d.guard(s, GUARD, (1,))  # a no-op: row locks serialise the writers
                s.execute(text("UPDATE t SET v = 2 WHERE id = 1"))
            with d.read() as s:
                assert s.scalar(text("SELECT v FROM t")) == 2
        finally:
            d.dispose()
