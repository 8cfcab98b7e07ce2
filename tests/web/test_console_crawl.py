"""Every console page a researcher can reach by clicking, on real data.

For each shipped study, on SQLite and PostgreSQL: simulated participants play the whole
study through a real ``trustscout serve`` (as ``trustscout simulate`` does), one real
participant stops in the middle of a mission (so the monitor has a row) and one withdraws;
then a researcher logs in through the login form and the crawl opens every page reachable
by links from ``/console`` — every participant's timeline, the monitor, summary (with and
without simulated sessions), every plot as SVG, PNG and CSV, the tables' CSVs, explorer, texts, payments, audit.  Any 4xx/5xx, a page
cut short by a template error, or a timeline that does not list every building the
participant reached fails the test.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from sqlalchemy import func, select

from tests.support.databases import fresh_database, load_config
from tests.support.driver import SCREEN, Player, follow
from tests.support.server import serving
from tests.web.crawl import Visit, crawl
from trustscout.services import researchers
from trustscout.sim.answers import AnswerKey
from trustscout.sim.driver import RunSpec, run
from trustscout.sim.server import local_preview
from trustscout.store.database import Database
from trustscout.store.models import Encounter, Participant, Session
from trustscout.study.config import load_file

ROOT = Path(__file__).resolve().parents[2]
EMAIL, PASSWORD = "crawler@example.org", "a long enough password"
STUDIES = ["demo", "wang2016", "rl_transparency"]
KINDS = [pytest.param("sqlite", id="sqlite"), pytest.param("postgres", id="postgres", marks=pytest.mark.postgres)]
BOTS = 3
CSRF = re.compile(r'name="csrf" value="([^"]+)"')
TIMELINE_ROW = re.compile(r"<tr(?: class=\"practice\")?>\s*<td>\d+")


def timeline_rows(html: str) -> int:
    """Rows of the per-building tables (one per session) on a timeline page."""
    tables = [part.split("</table>")[0] for part in html.split('data-testid="timeline"')[1:]]
    return sum(len(TIMELINE_ROW.findall(t)) for t in tables)


class KeyedPlayer(Player):
    """A real participant who answers eligibility, attention checks and the quiz as keyed."""

    key: AnswerKey = AnswerKey()

    def payload(self, step: dict[str, Any], policy: Any) -> dict[str, Any]:
        if step["kind"] == "eligibility":
            return {"answers": dict(self.key.eligible), "screen": SCREEN}
        return super().payload(step, policy)


def _player(c: httpx.Client, slug: str, label: str, key: AnswerKey) -> KeyedPlayer:
    p = KeyedPlayer(c, study=slug, params={"label": label}, quiz_answers=dict(key.quiz),
                    attention=dict(key.attention))
    p.key = key
    p.arrive()
    return p


@pytest.fixture(params=KINDS)
def kind(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture(params=STUDIES)
def played(request: pytest.FixtureRequest, kind: str, tmp_path: Path) -> Iterator[dict[str, Any]]:
    """A server over a database where ``BOTS`` simulated participants completed the study,
    one real participant is in the middle of a mission and one withdrew."""
    path = ROOT / "experiment_configs" / f"{request.param}.yaml"
    cfg = load_file(path)
    with fresh_database(kind, tmp_path) as url:
        slug = load_config(url, path).slug
        db = Database(url)
        researchers.create(db, EMAIL, PASSWORD)
        db.dispose()
        with serving(url, log=tmp_path / "server.log") as srv:
            records = run(RunSpec(url=srv.url, study=slug, participants=BOTS, concurrency=BOTS,
                                  human_model="random", seed=11, preview=local_preview(slug)),
                          key=AnswerKey.from_config(cfg))
            assert [r.error for r in records] == [None] * BOTS
            assert all(r.completed for r in records)
            with httpx.Client(base_url=srv.url, timeout=60) as c:
                key = AnswerKey.from_config(cfg)
                mid = _player(c, slug, "crawl-in-progress", key)
                real = {"n": 0}

                def second_real_building(step: dict[str, Any]) -> bool:
                    if step["kind"] == "encounter" and not step["mission"]["practice"]:
                        real["n"] += 1
                    return real["n"] >= 2

                mid.play(follow, until=second_real_building)
                quitter = _player(c, slug, "crawl-withdrawn", key)
                assert c.post("/api/v1/session/withdraw", headers=quitter.headers).status_code == 200
            yield {"url": url, "server": srv, "slug": slug, "log": tmp_path / "server.log"}


def _login(c: httpx.Client) -> None:
    page = c.get("/console/login")
    token = CSRF.search(page.text).group(1)  # type: ignore[union-attr]
    r = c.post("/console/login", data={"email": EMAIL, "password": PASSWORD, "csrf": token}, follow_redirects=False)
    assert r.status_code == 303, r.text


def _problems(pages: dict[str, Visit]) -> list[str]:
    out = []
    for v in pages.values():
        if v.status >= 400 or v.status == 0:
            out.append(f"{v.status} {v.url} (linked from {v.referrer}): {v.body[:300]}")
        elif v.content_type.startswith("text/html") and not v.body.rstrip().endswith("</html>"):
            out.append(f"{v.url}: the page stops before </html>")
    return out


def _encounters_per_code(url: str) -> dict[str, int]:
    db = Database(url)
    try:
        with db.read() as s:
            rows = s.execute(
                select(Participant.code, func.count(Encounter.id))
                .join(Session, Session.participant_id == Participant.id)
                .outerjoin(Encounter, Encounter.session_id == Session.id)
                .group_by(Participant.code)
            ).all()
        return {code: n for code, n in rows}
    finally:
        db.dispose()


def test_every_console_page_reachable_by_links_opens_on_real_data(played: dict[str, Any]) -> None:
    slug = played["slug"]
    with httpx.Client(base_url=played["server"].url, timeout=120) as c:
        _login(c)
        pages = crawl(c)
    problems = _problems(pages)
    assert not problems, "\n".join(problems) + "\n" + played["log"].read_text()[-3000:]

    paths = {httpx.URL(u).path for u in pages}
    study = f"/console/studies/{slug}"
    for expected in ("", "/monitor", "/participants", "/summary", "/explorer", "/texts.txt",
                     "/plots/marginals.svg", "/plots/marginals.png", "/plots/marginals.csv",
                     "/plots/agreement.svg", "/plots/missions.svg", "/plots/flow.svg",
                     "/tables/by-factor.csv", "/tables/by-condition.csv", "/payments.csv", "/export.zip"):
        assert f"{study}{expected}" in paths, f"{study}{expected} never reached"
    assert "/console/audit" in paths
    ticked = {("include_simulated", "true"), ("include_test", "true")}
    assert any(httpx.URL(u).path == f"{study}/summary" and ticked <= set(httpx.URL(u).params.multi_items())
               for u in pages), "the summary with simulated participants was never opened"

    # Every participant's timeline was opened and lists every building they reached.
    expected_rows = _encounters_per_code(played["url"])
    assert sum(n > 0 for n in expected_rows.values()) == BOTS + 1
    for code, n in expected_rows.items():
        page = pages.get(f"{played['server'].url}{study}/participants/{code}")
        assert page is not None, f"the timeline of {code} is not linked from the console"
        assert timeline_rows(page.body) == n, f"timeline of {code} does not list its {n} buildings"
    # The in-progress participant is on the monitor, with a link to the timeline.
    monitor = pages[f"{played['server'].url}{study}/monitor"].body
    assert monitor.count(f'href="{study}/participants/') == 1
