"""The research archive as a researcher opens it in a spreadsheet: a participant's text that
would run as a formula is plain text in the CSV, the JSON keeps it exactly, and negative
numbers stay numbers (on SQLite and PostgreSQL, downloaded through the console)."""

from __future__ import annotations

import csv
import io
import json
import zipfile
from pathlib import Path

import pytest

from tests.support.driver import Player, follow
from tests.web.console_support import console_app, login

KINDS = [pytest.param("sqlite", id="sqlite"), pytest.param("postgres", id="postgres", marks=pytest.mark.postgres)]
QUIZ = {"gear_cost": "Three minutes", "who_decides": "You"}
FORMULA = '=HYPERLINK("http://evil.example/?leak="&A1,"Click for your bonus")'


def _csv(z: zipfile.ZipFile, table: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(z.read(f"data/study-demo_table-{table}_data.csv").decode("utf-8"), newline="")))


@pytest.mark.parametrize("kind", KINDS)
def test_a_typed_formula_is_text_in_the_csv_and_raw_in_the_json(kind: str, tmp_path: Path) -> None:
    with console_app(tmp_path, kind) as (client, _url):
        p = Player(client, params={"PROLIFIC_PID": "5f0c1a2b3c4d5e6f7a8b9c77"}, quiz_answers=QUIZ,
                   attention={"attention_1": 5, "comments": FORMULA})
        p.arrive()
        p.play(follow)
        assert p.step["kind"] == "completion"
        login(client)
        r = client.get("/console/studies/demo/export.zip")
        assert r.status_code == 200
    z = zipfile.ZipFile(io.BytesIO(r.content))
    [comment] = [a for a in _csv(z, "surveyitems") if a["item_id"] == "comments"]
    assert comment["value"] == "'" + FORMULA
    [raw] = [a for a in json.loads(z.read("json/study-demo_table-surveyitems_data.json")) if a["item_id"] == "comments"]
    assert raw["value"] == FORMULA
    # The robot's values are negative rewards: written as numbers, without a quote.
    values = [e["value_gear"] for e in _csv(z, "encounters")]
    assert values and all(v.startswith("-") and float(v) < 0 for v in values)
    assert not any(cell.startswith("'") for e in _csv(z, "encounters") for cell in e.values())
