"""SIGKILL a single-process server in the middle of a bot run, start it again: nothing is lost.

CI runs 20 bots; ``make bench-load`` runs the full 100 (``TRUSTSCOUT_FAULT_BOTS``).
"""

from __future__ import annotations

import asyncio
import os
import threading
import time
from pathlib import Path

import pytest

from tests.integration.conftest import DB_KINDS
from tests.integration.sequences import rows, sequence_problems
from tests.support.databases import DEMO, fresh_database, load_config
from trustscout.sim.answers import AnswerKey
from trustscout.sim.bot import SessionRecord
from trustscout.sim.driver import RunSpec, run_bots
from trustscout.sim.server import LocalServer, local_preview
from trustscout.study.config import load_file

BOTS = int(os.environ.get("TRUSTSCOUT_FAULT_BOTS", "20"))


def _count(url: str) -> int:
    return int(rows(url, "SELECT COUNT(*) FROM encounter WHERE choice IS NOT NULL")[0][0])


@pytest.mark.parametrize("kind", DB_KINDS)
def test_every_bot_finishes_after_a_sigkill_and_no_encounter_is_lost_or_doubled(
    kind: str, tmp_path: Path
) -> None:
    with fresh_database(kind, tmp_path) as url:
        load_config(url)
        key = AnswerKey.from_config(load_file(DEMO))
        srv = LocalServer(url, log=tmp_path / "server.log")
        srv.start()
        try:
            spec = RunSpec(srv.url, "demo", BOTS, BOTS, seed=11, retry_for=90.0, preview=local_preview("demo"))
            records: list[SessionRecord] = []
            runner = threading.Thread(target=lambda: records.extend(asyncio.run(run_bots(spec, key=key))))
            runner.start()
            deadline = time.monotonic() + 120
            # kill once the run is well under way: a few choices per bot recorded
            while _count(url) < 3 * BOTS and time.monotonic() < deadline and runner.is_alive():
                time.sleep(0.05)
            before = _count(url)
            srv.kill()
            time.sleep(1.0)  # bots see refused connections and keep retrying
            srv.start()
            runner.join(300)
        finally:
            srv.stop()
        assert before > 0, "the server was killed before any choice was recorded"
        assert not runner.is_alive()
        assert len(records) == BOTS
        assert [r.error for r in records if not r.completed] == []
        assert sum(r.retries for r in records) > 0, "the kill did not interrupt anyone"
        assert sequence_problems(url) == []
        per_session = rows(url, "SELECT session_id, COUNT(*) FROM encounter GROUP BY session_id")
        assert len(per_session) == BOTS
        assert {n for _, n in per_session} == {len(records[0].encounters)}  # everyone saw every building
        assert _count(url) > before
