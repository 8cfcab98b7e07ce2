"""The demo study as a new user plays it, through the real API (SQLite and PostgreSQL): one
condition whose robot errs (the apology and the post-error probe follow), the attention
item's requested answer labelled on screen, each mission in its own part of the town, one
injury wording, and minutes in one precision."""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
import yaml

from tests.support.databases import DEMO
from tests.support.driver import SCREEN, Player, Step, follow
from trustscout.settings import Settings
from trustscout.signing import mint_preview, server_key

DEMO_QUIZ = {"gear_cost": "Three minutes", "who_decides": "You"}
CONFIG = yaml.safe_load(DEMO.read_text("utf-8"))


def play(client: httpx.Client, condition: str) -> list[Step]:
    """A test participant in ``condition`` who follows the robot, every step to the end."""
    token = mint_preview(server_key(Settings()), "demo", "test", condition=condition)
    r = client.post("/api/v1/sessions", json={"study": "demo", "params": {"label": f"new-user-{condition}"},
                                              "screen": SCREEN, "test": True, "preview": token})
    assert r.status_code in (200, 201), r.text
    p = Player(client, quiz_answers=DEMO_QUIZ)
    p.token, p.step = r.json()["token"], r.json()["step"]
    p.history.append(p.step)
    assert p.play(follow)["kind"] == "completion"
    return p.history


@pytest.fixture(scope="module")
def played(server: object) -> Iterator[dict[str, list[Step]]]:
    with httpx.Client(base_url=server.url, timeout=30) as c:  # type: ignore[attr-defined]
        yield {cell: play(c, cell) for cell in ("decision_only", "transparent", "faulty_camera")}


def _strings(value: Any) -> Iterator[str]:
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, list):
        for v in value:
            yield from _strings(v)


def test_one_condition_errs_in_the_first_mission_says_so_and_probes_trust(played: dict[str, list[Step]]) -> None:
    steps = played["faulty_camera"]
    wrong = [i for i, s in enumerate(steps) if s["kind"] == "outcome" and s["outcome"]["robot_correct"] is False]
    assert wrong, "the faulty-camera robot never erred"
    i = wrong[0]
    outcome, report = steps[i], steps[i - 1]
    assert report["kind"] == "encounter" and not report["mission"]["practice"]
    assert report["mission"]["id"] == "north"  # a new user meets it in the first mission
    said = " ".join(r["text"] for r in report["report"])
    # The error follows from the world: gunmen inside, a camera that saw no one, a robot
    # that called it safe on the microphone alone, and a teammate who was injured.
    assert outcome["outcome"]["threat"] == "armed" and report["recommendation"] == "no_gear"
    assert "I think it is safe" in said and "My camera detects no one armed" in said
    assert outcome["outcome"]["injured"] is True
    after = " ".join(a["text"] for a in outcome["after"])
    assert f"my assessment of the {report['building']['name']} was wrong" in after
    probe = steps[i + 1]
    assert probe["kind"] == "survey" and [it["id"] for it in probe["survey"]["items"]] == ["trust_now"]
    # The other two conditions keep a robot that is right throughout (the contrast).
    for cell in ("decision_only", "transparent"):
        assert all(s["outcome"]["robot_correct"] for s in played[cell] if s["kind"] == "outcome"), cell


def test_the_attention_item_asks_for_a_label_the_participant_can_see(played: dict[str, list[Step]]) -> None:
    expected = {it["id"]: it["attention"]["expect"] for sv in CONFIG["surveys"] for it in sv["items"]
                if it.get("attention")}
    seen = 0
    for s in played["transparent"]:
        for item in s.get("survey", {}).get("items", []) if s["kind"] == "survey" else []:
            if item["id"] in expected:
                asked = re.findall(r'"([^"]+)"', item["prompt"])
                labels = {o["value"]: o["label"] for o in item["options"]}
                assert asked and all(a in labels.values() for a in asked), (item["prompt"], labels)
                assert [labels[v] for v in expected[item["id"]]] == asked
                seen += 1
    assert seen == 2  # after each of the two missions


def test_each_mission_keeps_to_its_own_part_of_the_town(played: dict[str, list[Step]]) -> None:
    rows: dict[str, set[float]] = {}
    for s in played["decision_only"]:
        if s["kind"] == "encounter":
            rows.setdefault(s["mission"]["id"], set()).update(b["y"] for b in s["map"]["buildings"])
    assert set(rows) == {"practice", "north", "south"}
    bands = {m: (min(ys), max(ys)) for m, ys in rows.items()}
    for m, (lo, hi) in bands.items():
        assert hi - lo < 100, (m, sorted(rows[m]))  # one row of the 600-high map
    assert bands["north"][1] < bands["practice"][0] and bands["practice"][1] < bands["south"][0], bands


def test_injury_has_one_wording_everywhere_a_participant_reads(played: dict[str, list[Step]], client: httpx.Client) -> None:
    shell = client.get("/s/demo")  # the interface strings (the outcome screen's among them)
    config = re.search(r'<script type="application/json" id="shell-config">(.*?)</script>', shell.text, re.S)
    assert config is not None
    texts = [t for cell in played.values() for s in cell for t in _strings(s)]
    joined = " ".join(texts + [config.group(1)]).lower()
    assert "you were injured" in joined and "injures you" in joined
    assert not re.search(r"\b(hurt|wounded|harmed)\b", joined)


def test_minutes_are_whole_on_every_screen(played: dict[str, list[Step]]) -> None:
    shown = []
    for s in (s for cell in played.values() for s in cell):
        if "status" in s and isinstance(s["status"], dict) and "minutes" in s["status"]:
            shown.append(s["status"]["minutes"])
        if s["kind"] == "outcome":
            shown.append(s["outcome"]["minutes"])
    assert len(shown) > 30
    fractional = [m for m in shown if not isinstance(m, int)]
    assert not fractional, fractional[:5]
    assert any(m > 4 for m in shown)  # mission time accumulates (travel included)

