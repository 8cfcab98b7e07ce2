"""A researcher in Chromium: log in, load a config with an error, fix it in place, preview a
condition as a test participant, then download the export and find the test session in it
only when asked for."""

from __future__ import annotations

import csv
import io
import re
import zipfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Page, expect

from tests.e2e.player import Player
from tests.support.databases import DEMO, fresh_database
from tests.support.server import serving
from trustscout.services import researchers
from trustscout.store.database import Database

pytestmark = pytest.mark.e2e
EMAIL, PASSWORD = "browser-researcher@example.org", "a password for the browser"
BROKEN = "threat_counts: {armed: 1, dragons: 1}"
FIXED = "threat_counts: {armed: 1, nbc: 1}"


@pytest.fixture(scope="module")
def console_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    tmp = tmp_path_factory.mktemp("console-e2e")
    with fresh_database("sqlite", tmp) as url:
        db = Database(url)
        researchers.create(db, EMAIL, PASSWORD)
        db.dispose()
        with serving(url, log=tmp / "server.log") as srv:
            yield srv.url


def test_login_load_fix_preview_and_export(page: Page, console_server: str, tmp_path: Path) -> None:
    base = console_server
    page.goto(f"{base}/console")
    expect(page).to_have_url(f"{base}/console/login?next=/console")
    page.fill("#email", EMAIL)
    page.fill("#password", PASSWORD)
    page.get_by_test_id("login").click()
    expect(page.locator("h1")).to_have_text("Studies")

    # A config with a mistake: the problem is shown with file, line and field; nothing stored.
    text = DEMO.read_text("utf-8").replace("slug: demo", "slug: e2edemo", 1)
    assert FIXED in text
    page.fill("#yaml_text", text.replace(FIXED, BROKEN, 1))
    page.locator("input[name=activate]").check()
    page.get_by_test_id("load-config").click()
    errors = page.get_by_test_id("config-errors")
    line = text[:text.index(FIXED)].count("\n") + 1  # the mission's line in the demo config
    expect(errors).to_contain_text(f"edited.yaml:{line}")
    expect(errors).to_contain_text("missions.0.generate.threat_counts.dragons")
    expect(errors).to_contain_text("unknown threat 'dragons'")
    expect(page.get_by_test_id("studies")).to_have_count(0)

    # Fix it where it is shown and submit again.
    box = page.locator("#yaml_text")
    box.fill(box.input_value().replace(BROKEN, FIXED, 1))
    page.locator("input[name=activate]").check()
    page.get_by_test_id("load-config").click()
    expect(page).to_have_url(f"{base}/console/studies/e2edemo")
    expect(page.get_by_test_id("study-status")).to_have_text("active")
    expect(page.get_by_test_id("condition-counts")).to_contain_text("transparent")
    expect(page.get_by_test_id("link-prolific")).to_contain_text("PROLIFIC_PID={{%PROLIFIC_PID%}}")

    # Preview the transparent condition: the participant pages, in a test session.
    page.get_by_test_id("preview-transparent").click()
    expect(page).to_have_url(re.compile(r"/s/e2edemo\?preview=v1\.[\w-]+\.[\w-]+$"))
    player = Player(page)
    player.wait_for_step()
    step = player.step()
    for _ in range(80):  # through the practice mission (the same robot in every condition)
        if step["kind"] == "encounter" and not step["mission"]["practice"]:
            break
        step = player.answer()
    assert step["kind"] == "encounter" and not step["mission"]["practice"]
    ids = [r["id"] for r in step["report"]]
    assert ids[:3] == ["decision", "Omega", "S"]  # the transparent set: decision, readings, confidence

    # Back in the console: the test session is counted apart and stays out of the export.
    page.goto(f"{base}/console/studies/e2edemo")
    expect(page.locator("main")).to_contain_text("Test sessions: 1")
    for include_test, rows in ((False, 0), (True, 1)):
        page.goto(f"{base}/console/studies/e2edemo")
        if include_test:
            page.locator("input[name=include_test]").check()
        with page.expect_download() as info:
            page.get_by_test_id("export").click()
        path = tmp_path / f"export-{include_test}.zip"
        info.value.save_as(path)
        z = zipfile.ZipFile(path)
        participants = list(csv.DictReader(io.StringIO(z.read("data/study-e2edemo_table-participants_data.csv").decode())))
        assert len(participants) == rows
        assert all(p["test"] == "true" and p["condition"] == "transparent" for p in participants)
        assert b"preview-" not in b"".join(z.read(n) for n in z.namelist())
