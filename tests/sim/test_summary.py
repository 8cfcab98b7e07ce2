"""The per-condition summary counts what happened at the real (non-practice) buildings."""

from __future__ import annotations

from trustscout.sim.bot import EncounterRecord, SessionRecord
from trustscout.sim.summary import render, summarise


def _enc(rec: str, choice: str, robot_correct: bool, practice: bool = False, injured: bool = False) -> EncounterRecord:
    return EncounterRecord("m1", practice, rec, choice, robot_correct, injured, 3.0)


def test_summary_by_hand() -> None:
    a = SessionRecord("a", final="completion", condition="c1", trust=0.5, mission_minutes={"m1": 20.0})
    # followed & right (threat) | ignored a right no_gear (wore gear, no threat: wrong) | practice (ignored)
    a.encounters = [_enc("gear", "gear", True), _enc("no_gear", "gear", True), _enc("gear", "no_gear", True, practice=True)]
    b = SessionRecord("b", final="completion", trust=1.0, mission_minutes={"m1": 30.0})
    # followed a wrong no_gear: threat present, no gear → injured, wrong decision
    b.encounters = [_enc("no_gear", "no_gear", False, injured=True)]
    dead = SessionRecord("c", final="consent", error="HTTP 500")
    s = summarise([a, b, dead], conditions={"b": "c1"})
    assert s["completed"] == 2 and s["failed"] == 1
    c1 = s["conditions"]["c1"]
    assert c1["participants"] == 2 and c1["buildings"] == 3
    assert c1["compliance"] == round(2 / 3, 4)
    assert c1["correct_decisions"] == round(1 / 3, 4)
    assert c1["robot_correct"] == round(2 / 3, 4)
    assert c1["injuries_per_participant"] == 0.5
    assert c1["mission_minutes"] == 25.0 and c1["trust"] == 0.75
    text = render(s)
    assert "c1" in text and "failed 1" in text and "c: HTTP 500" in text
