"""The shipped nginx in front of two ``trustscout serve`` processes over one PostgreSQL.

nginx is the Debian package, run unprivileged with ``deploy/nginx.conf`` (see
``nginx_proxy``: only the upstream servers, the listen port and file paths substituted).
Simulated participants play the demo study through it; one app process is frozen and then
SIGKILLed mid-run, with requests waiting inside it, and nginx must pass those on to the
other process (``proxy_next_upstream error timeout non_idempotent``) so that no participant
sees an error — safe only because every submission is idempotent per (session, seq).

Without nginx on the machine these tests fail, saying how to install it (``.ci/run`` does).
"""

from __future__ import annotations

import asyncio
import html
import os
import re
import signal
import threading
import time
from collections import Counter
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path

import httpx
import pytest

from tests.integration.nginx_proxy import Logged, Nginx, nginx_binary
from tests.integration.sequences import rows, sequence_problems
from tests.support.databases import DEMO, fresh_database, load_config
from trustscout.services import researchers
from trustscout.services.replay import replay_session
from trustscout.sim.answers import AnswerKey
from trustscout.sim.bot import SessionRecord
from trustscout.sim.driver import RunSpec, run_bots
from trustscout.sim.server import LocalServer, local_preview
from trustscout.store.database import Database
from trustscout.study.config import load_file

pytestmark = pytest.mark.postgres

CONCURRENCY, PARTICIPANTS = 8, 16
KILL_AFTER = 3  # sessions completed before one app process is frozen and killed
EMAIL, PASSWORD = "lead@example.org", "a long enough password"
CSRF = re.compile(r'name="csrf" value="([^"]+)"')


@contextmanager
def stack(tmp_path: Path) -> Iterator[tuple[str, list[LocalServer], Nginx]]:
    """A fresh PostgreSQL database with the demo study, two app processes, nginx in front."""
    nginx_binary()  # fail before building anything
    with fresh_database("postgres", tmp_path) as url, ExitStack() as st:
        load_config(url)
        apps = [st.enter_context(LocalServer(url, log=tmp_path / f"app{i}.log")) for i in range(2)]
        yield url, apps, st.enter_context(Nginx([a.port for a in apps], tmp_path))


def test_the_console_link_for_participants_opens_the_study_through_nginx(tmp_path: Path) -> None:
    """The link a researcher pastes into Prolific names the address they reached the console on
    (nginx must pass the Host header with its port), and the login holds across both processes."""
    with stack(tmp_path) as (url, _, proxy):
        db = Database(url)
        researchers.create(db, EMAIL, PASSWORD)
        db.dispose()
        with httpx.Client(base_url=proxy.url, timeout=30) as c:
            token = CSRF.search(c.get("/console/login").text).group(1)  # type: ignore[union-attr]
            login = c.post("/console/login", data={"email": EMAIL, "password": PASSWORD, "csrf": token})
            assert login.status_code == 303, login.text[:300]
            for _ in range(4):  # round-robin: each process in turn sees the login
                page = c.get("/console/studies/demo")
                assert page.status_code == 200, page.text[:300]
            links = sorted({html.unescape(m) for m in re.findall(r'https?://[^\s"<>]+/s/demo\?[^\s"<>]*', page.text)})
            assert len(links) == 3, links  # Prolific, MTurk and the labelled link
            assert all(link.startswith(f"{proxy.url}/s/demo?") for link in links), links
            labelled = next(link for link in links if "label=NAME" in link).replace("NAME", "from-the-console")
            opened = httpx.get(labelled, timeout=30)
            assert opened.status_code == 200 and "<html" in opened.text.lower()
        served = Counter(line.upstreams[-1] for line in proxy.log())
        assert len(served) == 2, served


def _final_ports(lines: list[Logged]) -> Counter[str]:
    return Counter(line.upstreams[-1] for line in lines)


def _run_and_kill(proxy: Nginx, victim: LocalServer) -> tuple[list[SessionRecord], int]:
    """Bots through nginx; once a few sessions are done, freeze then SIGKILL ``victim``."""
    key = AnswerKey.from_config(load_file(DEMO))
    # retry_for=0: a participant who sees one 502 or dropped connection gives up (an error)
    spec = RunSpec(proxy.url, "demo", PARTICIPANTS, CONCURRENCY, seed=14, retry_for=0.0,
                   preview=local_preview("demo"))
    records: list[SessionRecord] = []
    finished = threading.Semaphore(0)
    runner = threading.Thread(target=lambda: records.extend(asyncio.run(
        run_bots(spec, key=key, lean=True, on_done=lambda _: finished.release()))))
    runner.start()
    for _ in range(KILL_AFTER):
        assert finished.acquire(timeout=240), "the bots made no progress through nginx"
    assert victim.proc is not None
    os.killpg(victim.proc.pid, signal.SIGSTOP)  # frozen: the requests nginx sends it now wait
    time.sleep(1.0)
    before_kill = len(proxy.log())
    victim.kill()  # SIGKILL: the waiting requests' connections are reset or closed
    runner.join(300)
    assert not runner.is_alive(), "the bots did not finish within 5 minutes"
    return records, before_kill


def _each_step_stored_once(url: str, records: list[SessionRecord]) -> None:
    assert sequence_problems(url) == []  # per session: seqs 1..k and trials 0..n-1, each once
    # each participant's steps are all in one session, as many as the bot had answered; a label
    # link is a tag (every arrival is new), so an arrival passed on after its first try had
    # committed may leave a second session, empty: it must hold no step
    per_session = rows(url, "SELECT i.external_id, x.id, COUNT(s.id) FROM session x "
                            "JOIN identity i ON i.participant_id = x.participant_id "
                            "LEFT JOIN step s ON s.session_id = x.id GROUP BY i.external_id, x.id")
    with_steps = [(label, n) for label, _, n in per_session if n]
    assert sorted(with_steps) == sorted((r.label, r.steps) for r in records)
    chosen = rows(url, "SELECT session_id, COUNT(*) FROM encounter WHERE choice IS NOT NULL GROUP BY session_id")
    assert sorted(n for _, n in chosen) == sorted(len(r.encounters) for r in records)
    db = Database(url)
    try:
        # every session that holds choices (an arrival nginx retried may leave an empty one, checked above)
        for sid, _ in chosen:
            result = replay_session(db, sid)
            assert result.ok and result.encounters > 0, result.differences[:3]
    finally:
        db.dispose()


def test_sessions_through_nginx_complete_when_one_app_process_is_killed(tmp_path: Path) -> None:
    with stack(tmp_path) as (url, (victim, survivor), proxy):
        records, before_kill = _run_and_kill(proxy, victim)
        log = proxy.log()
        dead, alive = f"127.0.0.1:{victim.port}", f"127.0.0.1:{survivor.port}"
        # every session complete; no participant saw an error or had to retry
        assert len(records) == PARTICIPANTS
        assert [r.error for r in records if not r.completed] == []
        seen = [(q.endpoint, q.status) for r in records for q in r.requests if q.status != 200]
        assert seen == [] and sum(r.retries for r in records) == 0
        # round-robin: both processes served their share until the kill, only the survivor after
        served = _final_ports(log[:before_kill])
        assert set(served) == {dead, alive} and min(served.values()) > 0.3 * before_kill, served
        assert _final_ports(log[before_kill:]) == Counter({alive: len(log) - before_kill})
        # requests caught inside the killed process, POSTs included, were answered by the other
        passed_on = [line for line in log[before_kill:] if line.upstreams[0] == dead and line.status == 200]
        assert any(line.method == "POST" for line in passed_on), proxy.errors()[-2000:]
        assert {line.status for line in log} == {200}
        # the database holds each step once: no gap, no duplicate, nothing lost
        _each_step_stored_once(url, records)
