"""Several app processes over one database: any process serves any request.

PostgreSQL is the scale-out path: two ``trustscout serve`` processes on two ports, every
participant's consecutive requests alternating between them.  SQLite with ``--workers 2``
stays correct too (WAL, busy timeout, ``BEGIN IMMEDIATE``): the same checks pass.
"""

from __future__ import annotations

import asyncio
import itertools
import threading
from collections import defaultdict
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path

import httpx
import pytest

from tests.integration.sequences import rows, sequence_problems
from tests.support.databases import DEMO, fresh_database, load_config
from tests.support.driver import Player
from trustscout.services.replay import replay_session
from trustscout.sim.answers import AnswerKey
from trustscout.sim.driver import RunSpec, run_bots
from trustscout.sim.server import LocalServer, local_preview
from trustscout.store.database import Database
from trustscout.study.config import load_file

BOTS = 8


class Alternating(httpx.AsyncBaseTransport):
    """Sends each participant's n-th request to server n mod k (keyed by token, or label on arrival)."""

    def __init__(self, ports: list[int]) -> None:
        self.ports = ports
        self.counters: dict[str, itertools.count[int]] = defaultdict(itertools.count)
        self.served: dict[int, int] = defaultdict(int)
        self.inner = httpx.AsyncHTTPTransport()

    async def handle_async_request(self, request: httpx.Request) -> httpx.Response:
        who = request.headers.get("authorization") or request.content.decode()
        port = self.ports[next(self.counters[who]) % len(self.ports)]
        self.served[port] += 1
        request.url = request.url.copy_with(port=port)
        return await self.inner.handle_async_request(request)

    async def aclose(self) -> None:
        await self.inner.aclose()


@contextmanager
def servers(url: str, tmp: Path, count: int, workers: int = 1) -> Iterator[list[LocalServer]]:
    with ExitStack() as stack:
        yield [stack.enter_context(LocalServer(url, workers=workers, log=tmp / f"server{i}.log"))
               for i in range(count)]


def _bots_across(url: str, ports: list[int]) -> tuple[list, Alternating]:  # type: ignore[type-arg]
    key = AnswerKey.from_config(load_file(DEMO))
    transport = Alternating(ports)
    spec = RunSpec(f"http://127.0.0.1:{ports[0]}", "demo", BOTS, BOTS, seed=5, retry_for=30.0,
                   preview=local_preview("demo"))
    return asyncio.run(run_bots(spec, key=key, transport=transport)), transport


def _no_divergence(url: str) -> None:
    assert sequence_problems(url) == []
    db = Database(url)
    try:
        for (sid,) in rows(url, "SELECT id FROM session"):
            result = replay_session(db, sid)
            assert result.ok, result.differences[:3]
            assert result.encounters > 0
    finally:
        db.dispose()


def _duplicates_give_one_row(url: str, ports: list[int]) -> None:
    """20 identical submissions at once, half to each server: one row, 20 identical answers."""
    with httpx.Client(base_url=f"http://127.0.0.1:{ports[0]}", timeout=60) as c:
        p = Player(c, "demo", {"label": "double-clicker"})
        p.arrive()
        p.play(until=lambda s: s["kind"] == "encounter")
        step = p.step
        body = {"seq": step["seq"], "kind": "encounter", "payload": p.payload(step, lambda s: "gear")}
        headers = p.headers
    barrier = threading.Barrier(20)
    answers: list[httpx.Response] = []
    lock = threading.Lock()

    def send(i: int) -> None:
        with httpx.Client(timeout=60) as c:
            barrier.wait()
            r = c.post(f"http://127.0.0.1:{ports[i % 2]}/api/v1/session/steps", json=body, headers=headers)
            with lock:
                answers.append(r)

    threads = [threading.Thread(target=send, args=(i,)) for i in range(20)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert [r.status_code for r in answers] == [200] * 20
    assert len({r.content for r in answers}) == 1  # byte for byte the recorded response
    sid = rows(url, "SELECT s.id FROM session s JOIN identity i ON i.participant_id = s.participant_id "
                    "WHERE i.external_id = 'double-clicker'")[0][0]
    assert rows(url, f"SELECT COUNT(*) FROM step WHERE session_id = {sid} AND seq = {step['seq']}") == [(1,)]
    chosen = rows(url, f"SELECT COUNT(*) FROM encounter WHERE session_id = {sid} AND choice IS NOT NULL")
    assert chosen == [(1,)]


@pytest.mark.postgres
def test_two_processes_over_one_postgres_serve_alternating_requests_without_divergence(tmp_path: Path) -> None:
    with fresh_database("postgres", tmp_path) as url:
        load_config(url)
        with servers(url, tmp_path, 2) as (a, b):
            records, transport = _bots_across(url, [a.port, b.port])
            assert [r.error for r in records if not r.completed] == []
            assert min(transport.served.values()) > BOTS * 20  # both did real work
            _duplicates_give_one_row(url, [a.port, b.port])
        _no_divergence(url)


def test_sqlite_with_two_worker_processes_stays_correct(tmp_path: Path) -> None:
    with fresh_database("sqlite", tmp_path) as url:
        load_config(url)
        with servers(url, tmp_path, 1, workers=2) as (srv,):
            records, _ = _bots_across(url, [srv.port])
            assert [r.error for r in records if not r.completed] == []
            _duplicates_give_one_row(url, [srv.port, srv.port])
        _no_divergence(url)
