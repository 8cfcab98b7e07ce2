"""Checks on what the database holds after bots ran: no gap, no duplicate, overlap in time."""

from __future__ import annotations

from collections import defaultdict
from datetime import datetime

from sqlalchemy import create_engine, text

from trustscout.store.database import normalise_url


def rows(url: str, sql: str) -> list[tuple]:  # type: ignore[type-arg]
    engine = create_engine(normalise_url(url))
    try:
        with engine.connect() as c:
            return [tuple(r) for r in c.execute(text(sql))]
    finally:
        engine.dispose()


def sequence_problems(url: str) -> list[str]:
    """Every session's step seqs are 1..k and its encounter trial indices 0..n-1, each once."""
    problems: list[str] = []
    for table, col, start in (("step", "seq", 1), ("encounter", "trial_index", 0)):
        by: dict[int, list[int]] = defaultdict(list)
        for sid, n in rows(url, f"SELECT session_id, {col} FROM {table}"):
            by[sid].append(n)
        for sid, ns in by.items():
            if sorted(ns) != list(range(start, start + len(ns))):
                problems.append(f"session {sid}: {table}.{col} = {sorted(ns)}")
    return problems


def max_overlap(intervals: list[tuple[datetime, datetime]]) -> int:
    """The largest number of intervals open at one instant (sweep over start/end events)."""
    events = sorted([(a, 1) for a, _ in intervals] + [(b, -1) for _, b in intervals],
                    key=lambda e: (e[0], e[1]))
    best = cur = 0
    for _, d in events:
        cur += d
        best = max(best, cur)
    return best


def as_dt(v: object) -> datetime:
    return v if isinstance(v, datetime) else datetime.fromisoformat(str(v))
