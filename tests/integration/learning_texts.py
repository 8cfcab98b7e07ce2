"""What the learning robot tells the participant, parsed back and checked against its numbers.

``check_learned_text``: the ``learned`` text after an outcome ("my camera misses armed gunmen
10% of the time (it was 5%)"; "I expect going in without protective gear to cost 2.5 points
… (it was 2.2)"); ``check_asked``: the ``learned_update`` answer on demand.  Expected
numbers come from ``learning_reference`` (rounded from the robot's recorded floats).
"""

from __future__ import annotations

import re
from typing import Any

from tests.integration.learning_reference import HandRobot, cost, rates

MB_LEARNED = re.compile(r"my ([\w ]+?) (misses [\w ]+?|raises a false alarm) (\d+)% of the time(?: when nothing dangerous is there)? \(it was (\d+)%\)")
MF_LEARNED = re.compile(
    r"I expect (protective gear|going in without protective gear) to cost (-?[\d.]+) points when my "
    r"sensors read like this \(it was (-?[\d.]+)\), and (?:going in without it|protective gear) "
    r"(-?[\d.]+) points \(it was (-?[\d.]+)\)\.")
MB_ASKED = re.compile(r"My ([\w ]+?) (misses [\w ]+?|raises a false alarm) (\d+)% of the time(?: when nothing dangerous is there)?, (up|down) from (\d+)%")
MF_ASKED = re.compile(
    r"(?:has not yet changed my advice for any combination of sensor readings|has changed my advice for (\d+) of the (\d+) "
    r"combinations of sensor readings(, including this one)?)\. When my sensors read like this I now "
    r"expect protective gear to cost (-?[\d.]+) points and going in without it (-?[\d.]+) points; at the "
    r"start I expected (-?[\d.]+) and (-?[\d.]+)\.")


def rate_changes(before: dict[str, dict[str, str]], after: dict[str, dict[str, str]]) -> set[tuple[str, str, str, str]]:
    return {(label, kind, after[label][kind], before[label][kind])
            for label in before for kind in ("miss", "false_alarm") if before[label][kind] != after[label][kind]}


def parsed_rates(matches: list[tuple[str, ...]]) -> set[tuple[str, str, str, str]]:
    return {(m[0], "miss" if m[1].startswith("misses") else "false_alarm", m[2], m[3]) for m in matches}


def check_learned_text(text: str, mode: str, hand: HandRobot, change: dict[str, Any], update: dict[str, Any],
                       building: str) -> None:
    """The ``learned`` text states the update's own numbers (rounded as the robot rounds).

    ``change`` is the hand robot's update, ``update`` the recorded one (already shown equal
    within 1e-9): the texts are read off the recorded floats.
    """
    if mode == "model_based":
        expected = rate_changes(rates(update["believed_before"], hand.cfg), rates(update["believed_after"], hand.cfg))
        if expected:
            assert text.startswith(f"Now that I know what was in the {building}: ")
            assert parsed_rates(MB_LEARNED.findall(text)) == expected, text
        else:
            assert "have not moved by a whole percent" in text, text
        return
    m = MF_LEARNED.search(text)
    assert m is not None, text
    first = "gear" if m.group(1) == "protective gear" else "no_gear"
    second = "no_gear" if first == "gear" else "gear"
    assert first == change["action"]  # the entry of the recommendation comes first
    after, before = cost(update["q_after"]), cost(update["q_before"])
    assert (m.group(2), m.group(3), m.group(4), m.group(5)) == (
        after[first], before[first], after[second], before[second]), text
    flipped = (change["before"]["gear"] >= change["before"]["no_gear"]) != (
        change["after"]["gear"] >= change["after"]["no_gear"])
    assert ("The next time my sensors read like this, I will recommend" in text) == flipped, text


def check_asked(answer: str, mode: str, hand: HandRobot, enc: Any) -> None:
    """``learned_update`` on demand: the robot's current numbers against the start."""
    readings = dict(enc.readings)
    if mode == "model_based":
        expected = rate_changes(rates(hand.start, hand.cfg), rates(enc.model["believed"], hand.cfg))
        if not expected:
            assert answer.startswith("Nothing I have seen so far has changed what I think of my sensors. ["), answer
            return
        got = {(m[0], "miss" if m[1].startswith("misses") else "false_alarm", m[2], m[4])
               for m in MB_ASKED.findall(answer)}
        assert got == expected, (answer, got, expected)
        assert all((m[3] == "up") == (int(m[2]) > int(m[4])) for m in MB_ASKED.findall(answer))
        return
    m = MF_ASKED.search(answer)
    assert m is not None, answer
    sensors = hand.cfg["sensors"]
    combos: list[dict[str, str]] = [{}]
    for sid in sensors:
        combos = [{**c, sid: r} for c in combos for r in sensors[sid]["readings"]]
    start = HandRobot(hand.cfg, "model_free")
    flips = [c for c in combos if hand.recommend(c) != start.recommend(c)]
    if m.group(1) is None:
        assert not flips, answer
    else:
        assert (int(m.group(1)), int(m.group(2))) == (len(flips), len(combos)), answer
    here_flipped = hand.recommend(readings) != start.recommend(readings)
    assert (m.group(3) is not None) == here_flipped, answer
    now, was = cost(enc.model["q"]), cost(start.q_row(readings))
    assert m.group(4, 5, 6, 7) == (now["gear"], now["no_gear"], was["gear"], was["no_gear"]), answer
