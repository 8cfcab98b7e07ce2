"""A researcher's first steps against a running server (SQLite and PostgreSQL): the front
page, and ``trustscout simulate --url`` reporting each bot's condition through the
researcher API (the participant API never tells a bot its condition)."""

from __future__ import annotations

import json
from html.parser import HTMLParser

import httpx
import pytest

from tests.support.databases import DEMO
from tests.support.driver import Player
from trustscout.cli import main as cli_main
from trustscout.services import access, researchers
from trustscout.sim.server import local_preview
from trustscout.store.database import Database
from trustscout.study.conditions import cells
from trustscout.study.config import load_file

PASSWORD = "correct horse battery staple"
CELLS = {c.id for c in cells(load_file(DEMO))}


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "a":
            self.links.append(dict(attrs).get("href") or "")


def test_the_front_page_names_the_platform_and_links_the_console(client: httpx.Client) -> None:
    r = client.get("/")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/html")
    page = _Links()
    page.feed(r.text)
    assert "/console" in page.links
    assert "<h1>TrustScout</h1>" in r.text
    assert "study link" in r.text  # participants are told where they start
    assert client.get("/console").status_code in (200, 303)  # the link leads somewhere


def _researcher(db_url: str, email: str, role: str | None) -> None:
    db = Database(db_url)
    try:
        researchers.create(db, email, PASSWORD)
        access.set_admin(db, email, False)  # the first account on a database is made admin
        if role:
            access.grant(db, email, "demo", role)
    finally:
        db.dispose()


def test_simulate_against_a_url_reports_each_bots_condition(
    db_url: str, server: object, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _researcher(db_url, "analyst@lab.example", "analyst")
    monkeypatch.delenv("DATABASE_URL", raising=False)  # nothing but HTTP to the server
    monkeypatch.setenv("TRUSTSCOUT_PASSWORD", PASSWORD)
    code = cli_main(["simulate", "--study", "demo", "--participants", "4", "--url", server.url,  # type: ignore[attr-defined]
                     "--token", local_preview("demo"), "--researcher", "analyst@lab.example", "--json",
                     "--seed", "3"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    summary = json.loads(captured.out)
    assert summary["completed"] == 4
    assert "unknown" not in summary["conditions"], summary["conditions"]
    assert set(summary["conditions"]) <= CELLS
    assert sum(c["participants"] for c in summary["conditions"].values()) == 4


def test_the_conditions_route_answers_for_simulated_sessions_only(db_url: str, client: httpx.Client) -> None:
    _researcher(db_url, "reader@lab.example", "analyst")
    real = Player(client, params={"label": "sim-real-person"})
    real.arrive()
    real.play(until=lambda s: s["kind"] == "survey")
    bot = Player(client, params={"label": "sim-a-bot"}, simulated=True)
    bot.arrive()
    bot.play(until=lambda s: s["kind"] == "survey")
    with httpx.Client(base_url=str(client.base_url), timeout=30) as c:
        page = c.get("/console/login")
        csrf = c.cookies["ts_login_csrf"]
        assert page.status_code == 200
        c.post("/console/login", data={"email": "reader@lab.example", "password": PASSWORD, "csrf": csrf})
        r = c.get("/api/v1/researcher/studies/demo/simulated/conditions")
    assert r.status_code == 200, r.text
    found = r.json()["conditions"]
    assert found.get("sim-a-bot") in CELLS
    assert "sim-real-person" not in found


def test_simulate_with_a_wrong_password_warns_and_still_reports(
    db_url: str, server: object, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _researcher(db_url, "typo@lab.example", "analyst")
    monkeypatch.delenv("DATABASE_URL", raising=False)
    monkeypatch.setenv("TRUSTSCOUT_PASSWORD", "not the password")
    code = cli_main(["simulate", "--study", "demo", "--participants", "1", "--url", server.url,  # type: ignore[attr-defined]
                     "--token", local_preview("demo"), "--researcher", "typo@lab.example", "--json"])
    captured = capsys.readouterr()
    assert code == 0
    assert "could not log in as typo@lab.example: wrong email or password" in captured.err
    assert json.loads(captured.out)["completed"] == 1
