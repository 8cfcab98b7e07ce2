"""Core statements compiled once and run on the DBAPI cursor of the session's connection.

Why: on SQLite, SQLAlchemy's per-statement execution (execution context, parameter
processing, result set-up, events) cost five to ten times the statement itself (a prebuilt
one-row SELECT: 33 µs against 6 µs on the cursor; BENCHMARKS.md, Load, fifth pass), and a
participant's step runs about eight.  What is sent is what SQLAlchemy would send: the
statement is compiled by the connection's own dialect (PostgreSQL's casts included) and each
value goes through the column type's own bind processor (JSON by ``json_codec``, datetimes
in SQLite's text form); each result value through the type's result processor.

Two duties SQLAlchemy's execution carries are kept here: a database error is raised as
SQLAlchemy's (``DBAPIError.instance``), so the app answers 503 for an unreachable database as
before; and an optimistic SQLite transaction (``Database.optimistic``) is upgraded to a write
transaction before the first statement that writes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from sqlalchemy import Select, exc, inspect, select
from sqlalchemy.engine import Connection, Dialect
from sqlalchemy.orm import Mapper, Session, make_transient_to_detached
from sqlalchemy.orm.attributes import instance_state
from sqlalchemy.sql import ClauseElement

#: ``Connection.info`` key of a pending upgrade (``database._Upgrade``): how an optimistic
#: read transaction becomes a write one at its first write.
UPGRADE = "trustscout_upgrade"

Proc = Callable[[Any], Any] | None


def upgrade_before_write(conn: Connection, dbapi: Any) -> None:
    """Upgrade a pending optimistic transaction (once) before its first write."""
    upgrade = conn.info.pop(UPGRADE, None)
    if upgrade is not None:
        upgrade(dbapi)


class _Compiled:
    def __init__(self, stmt: ClauseElement, dialect: Dialect) -> None:
        c = stmt.compile(dialect=dialect)
        self.sql = c.string
        self.names: Sequence[str] | None = c.positiontup  # None: named parameters
        self.binds: dict[str, Proc] = {
            name: bind.type._cached_bind_processor(dialect) for name, bind in c.binds.items()
        }
        #: Values the statement carries itself (a LIMIT, a literal in a comparison).
        self.fixed = {name: bind.effective_value for name, bind in c.binds.items() if not bind.required}
        self.order = [(n, self.binds[n]) for n in self.names] if self.names is not None else None
        # A SELECT's columns; a write's RETURNING columns, the dialect's implicit ones included
        # (PostgreSQL returns a new row's id unasked).
        cols = stmt.selected_columns if isinstance(stmt, Select) else (c.returning or ())
        self.result_types = [col.type for col in cols]
        self.results: list[Proc] | None = None  # set at the first execution (needs the cursor)

    def args(self, params: dict[str, Any]) -> Any:
        if self.fixed:
            params = {**self.fixed, **params}
        if self.order is not None:
            return [p(params[n]) if p is not None else params[n] for n, p in self.order]
        return {n: (p(params[n]) if p is not None else params[n]) for n, p in self.binds.items()}


class Statement:
    """A Core statement run directly; ``writes`` when it is not a read (it upgrades first)."""

    def __init__(self, stmt: ClauseElement, writes: bool) -> None:
        self.stmt, self.writes = stmt, writes
        self._by_dialect: dict[type, _Compiled] = {}

    def compiled(self, dialect: Dialect) -> _Compiled:
        found = self._by_dialect.get(type(dialect))
        if found is None:
            found = self._by_dialect[type(dialect)] = _Compiled(self.stmt, dialect)
        return found


def _cursor(s: Session) -> tuple[Connection, Any]:
    """The transaction's connection and its DBAPI connection (``Session.connection()`` walks
    the session's state machine each time: kept per transaction)."""
    txn = s.get_transaction()
    kept = s.info.get("direct")
    if kept is not None and txn is not None and kept[0] is txn:
        return kept[1], kept[2]
    conn = s.connection()
    dbapi = conn.connection.dbapi_connection
    s.info["direct"] = (s.get_transaction(), conn, dbapi)
    return conn, dbapi


def run(s: Session, statement: Statement, params: dict[str, Any]) -> tuple[list[tuple[Any, ...]], int]:
    """Execute in ``s``'s transaction: the rows (result processors applied) and the row count."""
    conn, dbapi = _cursor(s)
    dialect = conn.dialect
    if statement.writes:
        upgrade_before_write(conn, dbapi)
    c = statement.compiled(dialect)
    args = c.args(params)
    try:
        cur = dbapi.cursor()
        cur.execute(c.sql, args)
        rows = cur.fetchall() if cur.description is not None else []
        rowcount = cur.rowcount
    except dialect.loaded_dbapi.Error as e:
        raise exc.DBAPIError.instance(c.sql, args, e, dialect.loaded_dbapi.Error, dialect=dialect) from e
    if c.results is None:
        codes = [d[1] for d in cur.description] if cur.description is not None else [None] * len(c.result_types)
        c.results = [t._cached_result_processor(dialect, code) for t, code in zip(c.result_types, codes, strict=True)]
    procs = c.results
    if rows and any(p is not None for p in procs):
        rows = [tuple(p(v) if p is not None else v for p, v in zip(procs, row, strict=True)) for row in rows]
    return rows, rowcount


class Load:
    """A SELECT of one mapped class's columns giving persistent, clean ORM instances.

    ``build`` adds the joins, conditions and order to ``select(columns)``.  Columns the
    mapping defers, and those named in ``leave``, are not read: they load on first access,
    as the ORM's deferred columns do.  A row whose object is already in the session's
    identity map gives that object, unchanged (as an ORM query does).
    """

    def __init__(self, cls: type, build: Callable[[Select[Any]], Select[Any]],
                 leave: Sequence[Any] = (), for_update: bool = False) -> None:
        self.mapper: Mapper[Any] = inspect(cls)
        skip = {getattr(a, "key", a) for a in leave}
        props = [p for p in self.mapper.column_attrs if not p.deferred and p.key not in skip]
        self.keys = [p.key for p in props]
        stmt = build(select(*(p.columns[0] for p in props)))
        if for_update:
            stmt = stmt.with_for_update(of=self.mapper.local_table)
        self.statement = Statement(stmt, writes=False)
        pk = self.mapper.get_property_by_column(self.mapper.primary_key[0]).key
        self.pk_at = self.keys.index(pk)

    def all(self, s: Session, params: dict[str, Any]) -> list[Any]:
        rows, _ = run(s, self.statement, params)
        return [self._instance(s, row) for row in rows]

    def first(self, s: Session, params: dict[str, Any]) -> Any:
        rows, _ = run(s, self.statement, params)
        return self._instance(s, rows[0]) if rows else None

    def _instance(self, s: Session, row: tuple[Any, ...]) -> Any:
        key = self.mapper.identity_key_from_primary_key([row[self.pk_at]])
        found = s.identity_map.get(key)
        if found is not None:
            return found
        obj = self.mapper.class_manager.new_instance()
        instance_state(obj).dict.update(zip(self.keys, row, strict=True))
        make_transient_to_detached(obj)  # its identity, the values committed, the rest to load
        s.add(obj)  # persistent and clean: no SQL
        return obj
