"""Loading a study config in the console: a config is stored whole or refused, never cut.

A config over the console's limit (2 MB) is refused with a page naming the limit and
nothing is stored; one under it is stored whole, up to its last section (``exclusions:``),
whether uploaded as a file or pasted into the text box.  On SQLite and PostgreSQL.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from tests.support.databases import DEMO
from tests.web.console_support import console_app, login
from trustscout.store.database import Database
from trustscout.store.models import Study, StudyVersion

KINDS = [pytest.param("sqlite", id="sqlite"), pytest.param("postgres", id="postgres", marks=pytest.mark.postgres)]
MB = 1 << 20
LIMIT_TEXT = "2 MB"


def padded_config(size: int, slug: str = "bigdemo") -> str:
    """The demo study under another slug, grown to ``size`` bytes by comment lines placed
    just before its last section, ``exclusions:`` (so a cut file would still parse)."""
    text = DEMO.read_text("utf-8").replace("slug: demo", f"slug: {slug}", 1)
    head, tail = text.split("\nexclusions:", 1)
    head, tail = head + "\n", "exclusions:" + tail
    line = "# " + "padding " * 12 + "\n"
    need = size - len((head + tail).encode("utf-8"))
    out = head + (line * (need // len(line) + 1))[: need - 1] + "\n" + tail
    assert len(out.encode("utf-8")) == size, len(out.encode("utf-8"))
    return out


@pytest.fixture(params=KINDS)
def app(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[tuple[TestClient, str, str]]:
    with console_app(tmp_path, request.param) as (client, url):
        yield client, url, login(client)


def _versions(url: str, slug: str) -> list[Any]:
    db = Database(url)
    try:
        with db.read() as s:
            rows = s.execute(select(StudyVersion.config_json).join(Study, Study.id == StudyVersion.study_id)
                             .where(Study.slug == slug)).all()
        return [r[0] for r in rows]
    finally:
        db.dispose()


def _upload(client: TestClient, csrf: str, text: str) -> Any:
    return client.post("/console/studies/load", data={"csrf": csrf},
                       files={"config_file": ("big.yaml", text.encode("utf-8"), "application/x-yaml")},
                       follow_redirects=False)


def _paste(client: TestClient, csrf: str, text: str) -> Any:
    return client.post("/console/studies/load", data={"csrf": csrf, "yaml_text": text},
                       files={"config_file": ("", b"", "application/octet-stream")}, follow_redirects=False)


@pytest.mark.parametrize("send", [_upload, _paste], ids=["upload", "paste"])
def test_a_config_over_the_limit_is_refused_with_the_limit_named_and_nothing_stored(app, send) -> None:  # type: ignore[no-untyped-def]
    client, url, csrf = app
    r = send(client, csrf, padded_config(int(2.2 * MB)))
    assert r.status_code == 413
    assert "text/html" in r.headers["content-type"]
    assert LIMIT_TEXT in r.text and "nothing was stored" in r.text
    assert _versions(url, "bigdemo") == []


@pytest.mark.parametrize("send", [_upload, _paste], ids=["upload", "paste"])
def test_a_config_just_under_the_limit_is_stored_whole(app, send) -> None:  # type: ignore[no-untyped-def]
    client, url, csrf = app
    r = send(client, csrf, padded_config(2 * MB - 100))
    assert r.status_code == 303, r.text[:500]
    assert r.headers["location"] == "/console/studies/bigdemo"
    [stored] = _versions(url, "bigdemo")
    assert [e["id"] for e in stored["exclusions"]] == ["attention", "idle", "quiz"]
