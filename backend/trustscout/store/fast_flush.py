"""A request's new and changed rows written with cached Core statements, before commit.

Why: on the participant's hot path the ORM's unit of work (sorting the session's objects,
building each UPDATE's parameter set, the per-statement ORM execution) cost several times
the statements it ran: about a quarter of the server's CPU per request (BENCHMARKS.md, Load,
fifth pass).  Here each mapped class gets, once, an INSERT (its id returned) and an UPDATE
per set of changed columns, run on the DBAPI cursor (``store.direct``); the objects are then
marked as freshly loaded, so the ORM's own flush at commit finds nothing left to do for them
and later changes in the same transaction are tracked as usual.

What is written is what the ORM would write: the same columns with the same values, through
the same column types (so JSON and datetimes are encoded by the same bind processors).  A
new object's unset columns get their Python-side defaults here, as the ORM gives them.  A
class this module cannot write as the ORM would (a composite or non-integer key, a server
default, an ``onupdate``, relationships) is left to the ORM, as are deletions.  No model
has relationships: foreign keys are set from ids of rows written earlier, so the order of
statements within one flush never matters.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from sqlalchemy import Table, bindparam, insert, inspect, update
from sqlalchemy.orm import Mapper, Session
from sqlalchemy.orm.exc import StaleDataError
from sqlalchemy.sql.schema import Column

from trustscout.store import direct


@dataclass
class _Plan:
    """How to write one mapped class."""

    table: Table
    pk: str  # the attribute key of the integer primary key
    pk_column: Column[Any]
    columns: dict[str, Column[Any]]  # attribute key -> column, primary key excluded
    insert: direct.Statement | None = None
    updates: dict[frozenset[str], direct.Statement] = field(default_factory=dict)

    def default(self, key: str) -> Any:
        """The value the ORM's INSERT would give an unset column (its Python default, else NULL)."""
        d = self.columns[key].default
        if d is None:
            return None
        return d.arg(None) if d.is_callable else d.arg  # type: ignore[attr-defined]

    def insert_all(self) -> direct.Statement:
        if self.insert is None:
            cols = {c.name: bindparam(f"v_{k}", type_=c.type) for k, c in self.columns.items()}
            self.insert = direct.Statement(insert(self.table).values(cols).returning(self.pk_column),
                                           writes=True)
        return self.insert

    def update_for(self, keys: frozenset[str]) -> direct.Statement:
        stmt = self.updates.get(keys)
        if stmt is None:
            cols = {self.columns[k].name: bindparam(f"v_{k}", type_=self.columns[k].type) for k in sorted(keys)}
            stmt = self.updates[keys] = direct.Statement(
                update(self.table).where(self.pk_column == bindparam("pk_")).values(cols), writes=True)
        return stmt


_PLANS: dict[type, _Plan | None] = {}


def _plan(cls: type) -> _Plan | None:
    if cls in _PLANS:
        return _PLANS[cls]
    mapper: Mapper[Any] = inspect(cls)
    plan = None
    table = mapper.local_table
    pks = mapper.primary_key
    simple = (isinstance(table, Table) and mapper.inherits is None and not mapper.relationships
              and len(pks) == 1 and pks[0].autoincrement in (True, "auto")
              and pks[0].type.python_type is int)
    if simple:
        columns: dict[str, Column[Any]] = {}
        pk_key = None
        for prop in mapper.column_attrs:
            col = prop.columns[0]
            if (len(prop.columns) != 1 or not isinstance(col, Column) or col.table is not table
                    or col.server_default is not None or col.onupdate is not None
                    or col.server_onupdate is not None):
                simple = False
                break
            if col is pks[0]:
                pk_key = prop.key
            else:
                columns[prop.key] = col
        if simple and pk_key is not None:
            plan = _Plan(table, pk_key, pks[0], columns)
    _PLANS[cls] = plan
    return plan


def flush(s: Session) -> None:
    """Write ``s``'s new and changed objects of the classes this module can write."""
    if not s.new and not s.dirty:
        return
    done = []
    for obj in s.new:
        plan = _plan(type(obj))
        state = inspect(obj)
        values = state.dict
        if plan is None or values.get(plan.pk) is not None:  # an explicit id: the ORM's business
            continue
        for key in plan.columns:
            if key not in values:
                values[key] = plan.default(key)
        rows, _ = direct.run(s, plan.insert_all(), {f"v_{k}": values[k] for k in plan.columns})
        values[plan.pk] = rows[0][0]
        done.append(state)
    for obj in s.dirty:
        plan = _plan(type(obj))
        if plan is None:
            continue
        state = inspect(obj)
        changed = {}
        for key in plan.columns.keys() - state.unmodified:
            added = state.attrs[key].history.added
            if added:
                changed[key] = added[0]
        if changed:
            params = {f"v_{k}": v for k, v in changed.items()}
            params["pk_"] = state.dict[plan.pk]
            _, count = direct.run(s, plan.update_for(frozenset(changed)), params)
            if count != 1:
                raise StaleDataError(f"UPDATE of {plan.table.name} id {params['pk_']} matched {count} rows")
        done.append(state)
    if done:
        _mark_loaded(s, done)


def _mark_loaded(s: Session, states: list[Any]) -> None:
    """Make the objects persistent in ``s`` with their current values as the committed ones:
    what the ORM does to the objects it has just written (``_register_persistent``)."""
    s._register_persistent(set(states))  # the ORM's own post-flush step (SQLAlchemy pinned)
