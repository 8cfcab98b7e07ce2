"""The SQLite write lock: one writer at a time across threads and processes, released on death.

Children are separate interpreters (``sys.executable -c``), like server worker processes.
"""

from __future__ import annotations

import fcntl
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

from sqlalchemy import text

from trustscout.store.database import Database
from trustscout.store.write_lock import WriteLock

CHILD_TIMEOUT_S = 30.0


def _spawn(code: str, *args: object) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code), *map(str, args)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )


def _finish(proc: subprocess.Popen[str]) -> str:
    out, err = proc.communicate(timeout=CHILD_TIMEOUT_S)
    assert proc.returncode == 0, f"child failed ({proc.returncode}):\n{err}"
    return out


def _wait_for(path: Path, timeout: float = CHILD_TIMEOUT_S) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert time.monotonic() < deadline, f"{path.name} never appeared"
        time.sleep(0.005)


def _counter_db(path: Path) -> Database:
    db = Database(f"sqlite:///{path}")
    with db.write() as s:
        s.execute(text("CREATE TABLE counter (id INTEGER PRIMARY KEY, n INTEGER NOT NULL)"))
        s.execute(text("INSERT INTO counter (id, n) VALUES (1, 0)"))
    return db


def _count(db: Database) -> int:
    with db.read() as s:
        return s.execute(text("SELECT n FROM counter WHERE id = 1")).scalar_one()


INCREMENTER = """
    import sys, time
    from pathlib import Path
    from sqlalchemy import text
    from trustscout.store.database import Database

    db_path, ready, go, times = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), int(sys.argv[4])
    db = Database(f"sqlite:///{db_path}")
    ready.touch()
    while not go.exists():
        time.sleep(0.002)
    for _ in range(times):
        with db.write() as s:
            n = s.execute(text("SELECT n FROM counter WHERE id = 1")).scalar_one()
            time.sleep(0.001)  # widen the read-modify-write window
            s.execute(text("UPDATE counter SET n = :n WHERE id = 1"), {"n": n + 1})
    db.dispose()
    print(times)
"""


def test_two_processes_incrementing_lose_no_updates(tmp_path: Path) -> None:
    db_file = tmp_path / "x.db"
    db = _counter_db(db_file)
    go = tmp_path / "go"
    times = 200
    procs = [_spawn(INCREMENTER, db_file, tmp_path / f"ready{i}", go, times) for i in range(2)]
    try:
        for i in range(2):
            _wait_for(tmp_path / f"ready{i}")
        go.touch()
        outs = [_finish(p) for p in procs]
    finally:
        for p in procs:
            p.kill()
            p.wait()
    assert [int(o) for o in outs] == [times, times]
    assert _count(db) == 2 * times
    assert (tmp_path / "x.db.writelock").is_file()
    db.dispose()


def test_threads_sharing_one_database_lose_no_updates(tmp_path: Path) -> None:
    db = _counter_db(tmp_path / "x.db")
    errors: list[BaseException] = []

    def work() -> None:
        try:
            for _ in range(40):
                with db.write() as s:
                    n = s.execute(text("SELECT n FROM counter WHERE id = 1")).scalar_one()
                    time.sleep(0.0005)
                    s.execute(text("UPDATE counter SET n = :n WHERE id = 1"), {"n": n + 1})
        except BaseException as e:  # noqa: BLE001 - reported by the assertion below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=CHILD_TIMEOUT_S)
    assert not errors
    assert _count(db) == 4 * 40
    db.dispose()


HOLDER = """
    import sys, time
    from pathlib import Path
    from trustscout.store.write_lock import WriteLock

    db_path, marker, asking, hold_s = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), float(sys.argv[4])
    with WriteLock(db_path).held():
        entered = time.time()
        marker.touch()
        while not asking.exists():  # the other process is about to ask for the lock
            time.sleep(0.002)
        time.sleep(hold_s)
        left = time.time()
    print(entered, left)
"""

WAITER = """
    import sys, time
    from pathlib import Path
    from trustscout.store.write_lock import WriteLock

    lock = WriteLock(sys.argv[1])
    Path(sys.argv[2]).touch()
    asked = time.time()
    with lock.held():
        entered = time.time()
    print(asked, entered)
"""


def _hold_while_another_asks(tmp_path: Path, asker: str) -> tuple[float, float, float, float]:
    """A HOLDER process takes the lock for 0.5 s; ``asker`` (a script printing its asked and
    entered times) starts while it holds it.  Returns (held, released, asked, entered)."""
    db_file, marker, asking = tmp_path / "x.db", tmp_path / "holding", tmp_path / "asking"
    holder = _spawn(HOLDER, db_file, marker, asking, 0.5)
    try:
        _wait_for(marker)
        waiter = _spawn(asker, db_file, asking)
        try:
            h_in, h_out = map(float, _finish(holder).split())
            w_asked, w_in = map(float, _finish(waiter).split())
        finally:
            waiter.kill()
            waiter.wait()
    finally:
        holder.kill()
        holder.wait()
    return h_in, h_out, w_asked, w_in


def test_a_second_process_enters_only_after_the_holder_releases(tmp_path: Path) -> None:
    h_in, h_out, w_asked, w_in = _hold_while_another_asks(tmp_path, WAITER)
    assert w_asked < h_out  # it really asked while the lock was held...
    assert w_in >= h_out  # ...and got in only once it was released: no overlap
    assert h_in < h_out


DB_WRITER = """
    import sys, time
    from pathlib import Path
    from sqlalchemy import text
    from trustscout.store.database import Database

    db = Database(f"sqlite:///{sys.argv[1]}")
    Path(sys.argv[2]).touch()
    asked = time.time()
    with db.write() as s:
        entered = time.time()
        s.execute(text("UPDATE counter SET n = n + 1 WHERE id = 1"))
    db.dispose()
    print(asked, entered)
"""


def test_database_write_in_another_process_queues_on_the_lock(tmp_path: Path) -> None:
    db = _counter_db(tmp_path / "x.db")
    _h_in, h_out, w_asked, w_in = _hold_while_another_asks(tmp_path, DB_WRITER)  # the lock only, no SQLite lock
    assert w_asked < h_out <= w_in
    assert _count(db) == 1
    db.dispose()


HOLD_FOREVER = """
    import sys, time
    from pathlib import Path
    from trustscout.store.write_lock import WriteLock

    with WriteLock(sys.argv[1]).held():
        Path(sys.argv[2]).touch()
        while True:
            time.sleep(60)
"""


def _can_flock_now(lock_file: Path) -> bool:
    fd = os.open(lock_file, os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    else:
        fcntl.flock(fd, fcntl.LOCK_UN)
        return True
    finally:
        os.close(fd)


def _take_in_thread(lock: WriteLock) -> threading.Event:
    """Set once a background thread has entered ``lock.held()`` (it leaves at once)."""
    entered = threading.Event()

    def take() -> None:
        with lock.held():
            entered.set()

    threading.Thread(target=take, daemon=True).start()
    return entered


def test_a_sigkilled_holder_releases_the_lock(tmp_path: Path) -> None:
    db_file, marker = tmp_path / "x.db", tmp_path / "holding"
    child = _spawn(HOLD_FOREVER, db_file, marker)
    try:
        _wait_for(marker)
        assert not _can_flock_now(tmp_path / "x.db.writelock")  # the child really holds it
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=CHILD_TIMEOUT_S)
    finally:
        child.kill()
        child.wait()
    assert child.returncode == -signal.SIGKILL
    assert _take_in_thread(WriteLock(str(db_file))).wait(timeout=1.0)


def test_a_forked_child_opens_its_own_lock_file(tmp_path: Path) -> None:
    # A child forked after the parent used the lock must not share the parent's open file
    # (flock would then let parent and child in together).
    marker = tmp_path / "child holding"
    lock = WriteLock(str(tmp_path / "x.db"))
    with lock.held():
        pass
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        try:
            with lock.held():
                marker.touch()
                time.sleep(0.5)
        finally:
            os._exit(0)
    try:
        _wait_for(marker, timeout=10.0)
        entered = _take_in_thread(lock)
        assert not entered.wait(timeout=0.2), "parent entered while the forked child held it"
        assert entered.wait(timeout=CHILD_TIMEOUT_S)  # and gets in once the child leaves
    finally:
        _reap(pid)


def _reap(pid: int, timeout: float = 5.0) -> None:
    deadline = time.monotonic() + timeout
    while os.waitpid(pid, os.WNOHANG) == (0, 0):
        if time.monotonic() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            return
        time.sleep(0.01)


def test_repeated_use_opens_the_lock_file_once(tmp_path: Path) -> None:
    lock = WriteLock(str(tmp_path / "x.db"))
    with lock.held():
        pass
    before = len(os.listdir("/proc/self/fd"))
    for _ in range(100):
        with lock.held(), lock.held():
            pass
    assert len(os.listdir("/proc/self/fd")) == before


TRY_FLOCK = """
    import fcntl, os, sys
    fd = os.open(sys.argv[1], os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print("blocked")
    else:
        print("acquired")
"""


def _other_process_flock(lock_file: Path) -> str:
    return _finish(_spawn(TRY_FLOCK, lock_file)).strip()


def test_nested_held_is_reentrant_and_releases_only_at_the_outer_exit(tmp_path: Path) -> None:
    db_file = tmp_path / "x.db"
    lock_file = tmp_path / "x.db.writelock"
    lock = WriteLock(str(db_file))
    seen: list[str] = []

    def nested() -> None:
        with lock.held():
            with lock.held(), lock.held():
                seen.append(_other_process_flock(lock_file))
            seen.append(_other_process_flock(lock_file))  # inner blocks exited, outer not
        seen.append(_other_process_flock(lock_file))  # outer exited

    t = threading.Thread(target=nested, daemon=True)
    t.start()
    t.join(timeout=CHILD_TIMEOUT_S)
    assert not t.is_alive(), "nested held() deadlocked"
    assert seen == ["blocked", "blocked", "acquired"]
    # and it can be taken again afterwards, in this process and in another
    with lock.held():
        assert _other_process_flock(lock_file) == "blocked"
    assert _other_process_flock(lock_file) == "acquired"


def test_in_memory_locks_create_no_file(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    for lock in (WriteLock(None), WriteLock(":memory:"), WriteLock("")):
        with lock.held(), lock.held():
            pass
        with lock.held():
            pass
    db = Database("sqlite://")
    with db.write() as s:
        s.execute(text("CREATE TABLE t (id INTEGER PRIMARY KEY, v TEXT)"))
        s.execute(text("INSERT INTO t (v) VALUES ('a'), ('b')"))
    with db.write() as s:
        s.execute(text("UPDATE t SET v = 'c' WHERE v = 'b'"))
    with db.read() as s:
        assert s.execute(text("SELECT v FROM t ORDER BY id")).scalars().all() == ["a", "c"]
    db.dispose()
    assert list(tmp_path.iterdir()) == []
