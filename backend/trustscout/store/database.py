"""Engine and session factory, built at start-up from a URL (never at import).

SQLite: WAL journal, foreign keys on, a busy timeout, and write transactions that take the
write lock up front (``BEGIN IMMEDIATE``), so two writers never deadlock upgrading a read
lock; read transactions stay deferred.  PostgreSQL: ``postgresql+psycopg://…`` with
pre-ping, so a dropped connection is replaced instead of failing the next request.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext
from pathlib import Path
from typing import Any

from sqlalchemy import Engine, create_engine, event, text
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session, sessionmaker

from trustscout import json_codec
from trustscout.store.write_lock import WriteLock

BUSY_TIMEOUT_S = 30.0


def normalise_url(url: str) -> str:
    """``postgres://`` and ``postgresql://`` mean psycopg 3 here."""
    for prefix in ("postgres://", "postgresql://"):
        if url.startswith(prefix):
            return "postgresql+psycopg://" + url[len(prefix):]
    return url


def make_engine(url: str, **kwargs: Any) -> Engine:
    url = normalise_url(url)
    parsed = make_url(url)
    kwargs.setdefault("json_serializer", json_codec.dumps)
    kwargs.setdefault("json_deserializer", json_codec.loads)
    if parsed.get_backend_name() == "sqlite":
        if parsed.database and parsed.database != ":memory:":
            Path(parsed.database).parent.mkdir(parents=True, exist_ok=True)
        engine = create_engine(
            url, connect_args={"timeout": BUSY_TIMEOUT_S, "check_same_thread": False}, **kwargs
        )
        _sqlite_events(engine)
        return engine
    kwargs.setdefault("pool_pre_ping", True)
    kwargs.setdefault("pool_size", 10)
    kwargs.setdefault("max_overflow", 20)
    kwargs.setdefault("pool_timeout", 10)
    return create_engine(url, **kwargs)


def _sqlite_events(engine: Engine) -> None:
    @event.listens_for(engine, "connect")
    def _connect(dbapi_conn: Any, _record: Any) -> None:
        dbapi_conn.isolation_level = None  # we issue BEGIN ourselves
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.execute(f"PRAGMA busy_timeout={int(BUSY_TIMEOUT_S * 1000)}")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn: Any) -> None:
        deferred = conn.get_execution_options().get("sqlite_deferred", False)
        conn.exec_driver_sql("BEGIN" if deferred else "BEGIN IMMEDIATE")


class Database:
    """``write()`` and ``read()`` give a session inside one transaction."""

    def __init__(self, url: str, **engine_kwargs: Any) -> None:
        self.url = normalise_url(url)
        self.engine = make_engine(self.url, **engine_kwargs)
        self.dialect = self.engine.dialect.name
        # No autoflush: services flush explicitly where a later query needs new rows, so a
        # request writes each changed row once, at commit.
        # Facts that never change once written (a version's content hash, a condition's
        # cell), looked up by id: shared by this database's sessions (``Session.info``).
        memo: dict[object, object] = {}
        self._writer = sessionmaker(self.engine, expire_on_commit=False, autoflush=False,
                                    info={"memo": memo})
        reader_engine = (
            self.engine.execution_options(sqlite_deferred=True)
            if self.dialect == "sqlite" else self.engine
        )
        self._reader = sessionmaker(reader_engine, expire_on_commit=False, autoflush=False,
                                    info={"memo": memo})
        self._write_lock: Callable[[], AbstractContextManager[object]] = (
            WriteLock(make_url(self.url).database).held if self.dialect == "sqlite" else nullcontext
        )

    @property
    def is_sqlite(self) -> bool:
        return self.dialect == "sqlite"

    @contextmanager
    def write(self) -> Iterator[Session]:
        # SQLite has one writer at a time: writers queue on store.write_lock (threads and
        # worker processes alike) rather than in SQLite's sleeping busy handler.
        with self._write_lock(), self._writer() as s, s.begin():
            yield s

    @contextmanager
    def read(self) -> Iterator[Session]:
        with self._reader() as s, s.begin():
            yield s

    def ping(self) -> None:
        with self.engine.connect().execution_options(sqlite_deferred=True) as c:
            c.execute(text("SELECT 1"))

    def dispose(self) -> None:
        self.engine.dispose()
