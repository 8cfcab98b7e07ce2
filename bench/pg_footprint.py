"""What one participant request costs PostgreSQL besides CPU (``python -m bench.pg_footprint``).

Plays ``--bots`` simulated participants through a real ``trustscout serve`` over a fresh
PostgreSQL database and reads, for that database only: SQL statements per request (the
server logs every statement of this database, ``ALTER DATABASE … SET log_statement = 'all'``,
counted in the server log by its ``user@database`` prefix), commits per request
(``pg_stat_database.xact_commit``; the log says which of them wrote) and bytes stored per
participant (``pg_database_size``).  Each statement is one network round trip between the app
and the database, each writing commit one WAL flush: the inputs of ``bench/capacity.py`` that are not CPU.  Writes
``var/bench/pg-footprint.json``.
"""

from __future__ import annotations

import argparse
import asyncio
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path
from typing import Any

import psycopg
from tests.support.databases import postgres_database

from bench.load import load_config
from trustscout.sim.answers import AnswerKey
from trustscout.sim.driver import RunSpec, run_bots
from trustscout.sim.server import LocalServer, local_preview
from trustscout.study.config import load_file

ROOT = Path(__file__).resolve().parents[1]
LOGS = "/var/log/postgresql/postgresql-*-main.log"


def _stats(dsn: str, name: str) -> tuple[int, int]:
    with psycopg.connect(dsn, autocommit=True) as c:
        size = c.execute("SELECT pg_database_size(%s)", [name]).fetchone()
        commits = c.execute("SELECT xact_commit FROM pg_stat_database WHERE datname = %s", [name]).fetchone()
    return int(size[0]), int(commits[0])  # type: ignore[index]


LINE = re.compile(r"^(\S+ \S+) \S+ \[(\d+)\] \S+@(\S+) LOG:  (?:statement|execute [^:]*): (.*)", re.M)


def _statements(log: Path, offset: int, name: str) -> tuple[int, int, list[float]]:
    """Statements, write transactions and study-lock holds (ms) of database ``name`` in the log.

    Every statement is a round trip, the pool's pre-ping (an empty query) and BEGIN/COMMIT
    included; a transaction that inserted, updated or deleted is one WAL flush at commit.  An
    arrival takes the study's advisory lock and holds it to its commit.
    """
    with log.open("rb") as f:
        f.seek(offset)
        text = f.read().decode(errors="replace")
    statements = writes = 0
    dirty: dict[str, bool] = {}
    locked: dict[str, datetime] = {}
    holds: list[float] = []
    for stamp, pid, db, sql in LINE.findall(text):
        if db != name or "pg_database_size" in sql or "pg_stat_database" in sql:
            continue
        statements += 1
        word = sql.lstrip().split(" ", 1)[0].upper()
        if "pg_advisory_xact_lock" in sql:
            locked[pid] = datetime.fromisoformat(stamp)
        if word in ("INSERT", "UPDATE", "DELETE"):
            dirty[pid] = True
        elif word in ("COMMIT", "ROLLBACK"):
            writes += dirty.pop(pid, False) and word == "COMMIT"
            if pid in locked:
                holds.append((datetime.fromisoformat(stamp) - locked.pop(pid)).total_seconds() * 1000)
    return statements, writes, holds


def measure(bots: int, concurrency: int, log: Path) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as d, postgres_database() as url:
        tmp, name = Path(d), url.rsplit("/", 1)[1]
        dsn = url.replace("postgresql+psycopg://", "postgresql://")
        env = {**os.environ, "DATABASE_URL": url}
        cfg = load_config(tmp, "footprint")
        for args in (("db", "upgrade"), ("study", "load", str(cfg), "--activate")):
            subprocess.run([sys.executable, "-m", "trustscout.cli", *args], env=env, check=True,
                           stdout=subprocess.DEVNULL)
        with psycopg.connect(dsn, autocommit=True) as c:
            c.execute(f"ALTER DATABASE \"{name}\" SET log_statement = 'all'")
        with LocalServer(url, log=tmp / "server.log", startup_timeout=120) as srv:
            size0, commits0 = _stats(dsn, name)
            offset = log.stat().st_size
            spec = RunSpec(srv.url, "footprint", bots, concurrency, seed=3, retry_for=0.0,
                           preview=local_preview("footprint"))
            records = asyncio.run(run_bots(spec, key=AnswerKey.from_config(load_file(cfg)), lean=True))
        # read once the server has stopped: a backend reports its counters when it exits
        time.sleep(1.0)
        size1, commits1 = _stats(dsn, name)
        statements, writes, holds = _statements(log, offset, name)
        requests = sum(len(r.requests) for r in records)
        return {"bots": bots, "completed": sum(r.completed for r in records), "requests": requests,
                "statements_per_request": statements / requests,
                "commits_per_request": (commits1 - commits0) / requests,  # pre-pings count as one
                "write_commits_per_request": writes / requests,
                "bytes_per_participant": (size1 - size0) / bots,
                "arrival_lock_ms_p50": statistics.median(holds) if holds else None,
                "arrival_lock_ms_max": max(holds) if holds else None, "arrivals": len(holds)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m bench.pg_footprint")
    p.add_argument("--bots", type=int, default=40)
    p.add_argument("--concurrency", type=int, default=4)
    p.add_argument("--log", type=Path, default=None, help=f"The PostgreSQL server log (default {LOGS}).")
    args = p.parse_args(argv)
    log = args.log or Path(sorted(glob.glob(LOGS))[-1])
    out = measure(args.bots, args.concurrency, log)
    path = ROOT / "var" / "bench" / "pg-footprint.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))
    return 0 if out["completed"] == args.bots else 1


if __name__ == "__main__":
    raise SystemExit(main())
