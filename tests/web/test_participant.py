"""The participant shell page: what it carries, and that every string the scripts use exists."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from trustscout.web.participant import STATIC, TEMPLATES, get_study_facts, router, strings

FACTS = {"demo": {"title": "Scouting the town", "language": "en", "min_screen": {"width": 1100, "height": 650}}}


@pytest.fixture()
def client() -> TestClient:
    return _client(FACTS.get)


def _client(facts: object) -> TestClient:
    """The page router alone, its study lookup replaced (the full app is driven in tests/e2e)."""
    app = FastAPI()
    app.include_router(router)
    app.dependency_overrides[get_study_facts] = lambda: facts
    return TestClient(app)


class _Shell(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.lang = ""
        self.title = ""
        self.config = ""
        self.scripts: list[str] = []
        self.testids: list[str] = []
        self._in: str | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "html":
            self.lang = a.get("lang") or ""
        if tag == "title":
            self._in = "title"
        if tag == "script" and a.get("id") == "shell-config":
            self._in = "config"
        if tag == "script" and a.get("src"):
            self.scripts.append(a["src"] or "")
        if a.get("data-testid"):
            self.testids.append(a["data-testid"] or "")

    def handle_endtag(self, tag: str) -> None:
        self._in = None

    def handle_data(self, data: str) -> None:
        if self._in == "title":
            self.title += data
        elif self._in == "config":
            self.config += data


def test_shell_carries_the_studys_title_language_and_minimum_screen(client: TestClient) -> None:
    res = client.get("/s/demo", params={"PROLIFIC_PID": "p1", "STUDY_ID": "s", "SESSION_ID": "x"})
    assert res.status_code == 200
    shell = _Shell()
    shell.feed(res.text)
    assert shell.title == "Scouting the town"
    assert shell.lang == "en"
    config = json.loads(shell.config)
    assert config["slug"] == "demo"
    assert config["min_screen"] == {"width": 1100, "height": 650}
    assert config["api"] == "/api/v1"
    assert shell.scripts == ["/static/js/app.js"]
    assert "withdraw" in shell.testids
    # the participant's identifiers are read by the page from its URL, never echoed into it
    assert "p1" not in res.text


def test_shell_is_never_cached_and_loads_only_its_own_assets(client: TestClient) -> None:
    res = client.get("/s/demo")
    assert res.headers["cache-control"] == "no-store"
    csp = res.headers["content-security-policy"]
    assert "script-src 'self'" in csp and "frame-ancestors 'none'" in csp
    assert "http" not in re.sub(r"https?://127\.0\.0\.1", "", res.text.split("</head>")[0])


def test_an_unknown_study_gets_a_plain_404_page(client: TestClient) -> None:
    res = client.get("/s/nope")
    assert res.status_code == 404
    assert "This study is not open" in res.text


def test_study_text_in_the_title_is_escaped() -> None:
    res = _client(lambda slug: {"title": "<script>alert(1)</script>", "language": "en"}).get("/s/x")
    assert "<script>alert(1)</script>" not in res.text
    assert "&lt;script&gt;" in res.text


def test_every_interface_string_the_scripts_use_is_shipped_in_english() -> None:
    """A missing key would show the participant the word 'undefined'."""
    shipped = strings("en")
    used: set[str] = set()
    for path in (STATIC / "js").glob("*.js"):
        used |= set(re.findall(r"\bS\.(\w+)", path.read_text("utf-8")))
    shell = (TEMPLATES / "participant" / "shell.html").read_text("utf-8")
    used |= set(re.findall(r"strings\.(\w+)", shell)) | set(re.findall(r'data-s="(\w+)"', shell))
    assert used, "the scripts read their words from S"
    assert sorted(used - set(shipped)) == []


def test_every_module_the_scripts_import_exists() -> None:
    names = {p.name for p in (STATIC / "js").glob("*.js")}
    for path in (STATIC / "js").glob("*.js"):
        for target in re.findall(r'from "\./([\w-]+\.js)"', path.read_text("utf-8")):
            assert target in names, f"{path.name} imports missing {target}"


def test_every_art_file_the_scripts_name_exists() -> None:
    art = {p.stem for p in (STATIC / "art").glob("*.svg")}
    named: set[str] = set()
    for path in (STATIC / "js").glob("*.js"):
        named |= set(re.findall(r'art\("([\w-]+)"\)', path.read_text("utf-8")))
    named |= {f"{e}-marker" for e in ("robot", "dog")} | {"robot", "dog", "building-current", "building-visited"}
    assert sorted(named - art) == []


def test_a_stored_language_outside_the_strings_folder_reads_no_file_there(tmp_path) -> None:
    import os

    (tmp_path / "secret.json").write_text(json.dumps({"stolen": "server file"}), encoding="utf-8")
    folder = TEMPLATES / "participant" / "strings"
    language = os.path.relpath(tmp_path / "secret", folder)
    page = _client({"demo": {**FACTS["demo"], "language": language}}.get).get("/s/demo")
    assert page.status_code == 200
    assert "server file" not in page.text
