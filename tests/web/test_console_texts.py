"""The ethics-board download (``/console/studies/demo/texts.txt``, on SQLite and PostgreSQL):
every survey item with the answers it offers, the quiz with its answers, the flow texts and
each building's outcome screen, per condition; the CLI's ``study texts`` prints the same."""

from __future__ import annotations

import pytest

from tests.integration.conftest import DB_KINDS
from tests.support.databases import DEMO
from tests.web.console_support import console_app, login
from trustscout.cli import main as cli_main
from trustscout.study.conditions import cells
from trustscout.study.config import load_file


@pytest.fixture(scope="module", params=DB_KINDS)
def download(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> str:
    with console_app(tmp_path_factory.mktemp("texts"), request.param) as (client, _url):
        login(client)
        r = client.get("/console/studies/demo/texts.txt")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/plain")
    return r.text


def _block(text: str, head: str) -> str:
    """The lines from ``head`` to the next item (``  - ``) or section."""
    start = text.index(head)
    lines = text[start:].splitlines()
    out = [lines[0]]
    for line in lines[1:]:
        if not line.startswith("      "):
            break
        out.append(line.strip())
    return "\n".join(out)


def test_every_survey_item_comes_with_the_answers_it_offers(download: str) -> None:
    games = _block(download, "  - games (likert)")
    assert [f"{i} = {a}" for i, a in enumerate(["Never", "Rarely", "Sometimes", "Often", "Daily"], 1)] \
        == games.splitlines()[1:]
    gender = _block(download, "  - gender (choice)")
    for option in ("woman", "man", "non-binary", "prefer not to say"):
        assert option in gender.splitlines()
    assert "from 0 to 100 in steps of 5, from 'Very low' to 'Very high'" in _block(download, "  - tlx_mental (tlx)")
    assert "a whole number from 0 to 120 years" in _block(download, "  - age (numeric)")
    assert "free text" in _block(download, "  - comments (text; optional)")
    trust = _block(download, "  - trust_dependable (likert)")
    assert trust.splitlines()[1] == "1 = Strongly disagree" and trust.splitlines()[-1] == "7 = Strongly agree"


def test_the_quiz_is_there_with_its_answers(download: str) -> None:
    quiz = _block(download, "  - gear_cost: What does putting on protective gear cost you?")
    assert {"Nothing", "Three minutes", "Health points", "correct answer: Three minutes"} <= set(quiz.splitlines())
    assert "correct answer: You" in _block(download, "  - who_decides: Who decides whether you wear protective gear?")


def test_each_condition_has_its_section_with_flow_texts_and_outcomes(download: str) -> None:
    cfg = load_file(DEMO)
    ids = [c.id for c in cells(cfg)]
    heads = [line for line in download.splitlines() if line.startswith("Condition ")]
    assert [h.split(":")[0].removeprefix("Condition ") for h in heads] == ids
    for i, cid in enumerate(ids):
        section = download.split(heads[i])[1].split("\nCondition ")[0]
        for name in ("[consent]", "[instructions]", "[debrief]"):
            assert name in section, (cid, name)
        # Every building's outcome screen, for both choices: the interface strings themselves.
        assert "You were injured." in section and "You were not injured." in section
        assert "The robot's recommendation was right." in section
        assert section.count("(entered with protective gear") == section.count("(entered without protective gear")


def test_the_cli_prints_the_same_download(download: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["study", "texts", str(DEMO)]) == 0
    assert capsys.readouterr().out == download

