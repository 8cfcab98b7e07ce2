"""CPU seconds read from /proc (Linux): a process group's, this process's, the machine's.

Why: on a two-core machine shared by the server, its database and the bots, "requests per
second" alone cannot say who ran out of CPU; CPU milliseconds per request, per side, can.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

TICK = os.sysconf("SC_CLK_TCK")


def _processes() -> Iterator[tuple[str, list[str]]]:
    """(name, the stat fields after the name) of every live process."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue  # it exited while we looked
        yield text[text.index("(") + 1:text.rindex(")")], text.rsplit(")", 1)[1].split()


def _ticks(fields: list[str]) -> int:
    return int(fields[11]) + int(fields[12])  # utime + stime, in ticks


def group_cpu(pgid: int) -> float:
    """utime + stime of every live process in process group ``pgid`` (server and workers)."""
    return sum(_ticks(f) for _, f in _processes() if int(f[2]) == pgid) / TICK  # fields: state ppid pgrp ...


#: PostgreSQL's own processes that work for every database's writes (WAL, checkpoints).
SHARED = ("walwriter", "checkpointer", "background writer")


def _title(pid: str) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def postgres_cpu(database: str | None = None) -> float:
    """utime + stime of every process named ``postgres`` (the backends serving the test).

    With ``database``, only that database's backends (their process title names it) and the
    WAL writer, checkpointer and background writer: on a machine shared with other users of
    the same server, their backends are not the benchmark's cost.
    """
    total = 0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        if not text[text.index("(") + 1:text.rindex(")")].startswith("postgres"):
            continue
        if database is not None:
            title = _title(stat.parent.name)
            if f" {database} " not in title and not any(s in title for s in SHARED):
                continue
        total += _ticks(text.rsplit(")", 1)[1].split())
    return total / TICK


def own_cpu() -> float:
    t = os.times()
    return t.user + t.system


def machine_busy() -> tuple[float, float]:
    """(busy, total) CPU seconds of the whole machine since boot, from /proc/stat."""
    parts = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = parts[3] + parts[4]
    total = sum(parts[:8])
    return (total - idle) / TICK, total / TICK
