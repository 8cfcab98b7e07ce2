"""A reader of the ``policy_readings`` text: the grammar a lay reader is promised, parsed back.

    text    = "I recommend " ACT " whatever my sensors read."
            | "I recommend " ACT " only when " RULE ". In every other case I recommend " REST "."
            | "I recommend " ACT " in " N " cases. " ("Case " i ": when " RULE ". ")+
              "In every other case I recommend " REST "."
    RULE    = COND (", and " COND)*
    COND    = PHRASE | "either " PHRASE (" or " PHRASE)+      (phrases of one sensor)

Phrases are matched whole against the sensors' own reading phrases (they may themselves hold
"or" and commas: "a nuclear, biological or chemical hazard").  Written from the grammar, not
from the code that renders it.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from itertools import product

ACT = {"protective gear": "gear", "going in without protective gear": "no_gear"}
REST = {"gear": "going in without it", "no_gear": "wearing it"}


class Unreadable(AssertionError):
    pass


def _phrases(sensors: Sequence) -> dict[str, tuple[str, str]]:  # type: ignore[type-arg]
    out = {}
    for s in sensors:
        for r in s.readings:
            out[s.phrase(r)] = (s.id, r)
    return out


def _group(text: str, phrases: Mapping[str, tuple[str, str]]) -> list[list[tuple[str, str]]]:
    """Every way ``text`` splits into known phrases joined by " or "."""
    ways = [[phrases[text]]] if text in phrases else []
    for p, sr in phrases.items():
        if text.startswith(p + " or "):
            for rest in _group(text[len(p) + 4:], phrases):
                ways.append([sr, *rest])
    return ways


def _condition(text: str, phrases: Mapping[str, tuple[str, str]]) -> tuple[str, frozenset[str]]:
    if text in phrases:
        sensor, reading = phrases[text]
        return sensor, frozenset({reading})
    if not text.startswith("either "):
        raise Unreadable(f"not a condition: {text!r}")
    readings = [g for g in _group(text[len("either "):], phrases) if len(g) > 1]
    if len(readings) != 1:
        raise Unreadable(f"{len(readings)} readings of the either-group {text!r}")
    sensors = {s for s, _ in readings[0]}
    if len(sensors) != 1:
        raise Unreadable(f"an either-group over several sensors: {text!r}")
    return sensors.pop(), frozenset(r for _, r in readings[0])


def _rule(text: str, phrases: Mapping[str, tuple[str, str]]) -> dict[str, frozenset[str]]:
    out: dict[str, frozenset[str]] = {}
    for part in text.split(", and "):
        sensor, readings = _condition(part, phrases)
        if sensor in out:
            raise Unreadable(f"two conditions on the {sensor} in {text!r}")
        out[sensor] = readings
    return out


def parse(text: str, sensors: Sequence) -> dict[str, str]:  # type: ignore[type-arg]
    """The policy the text states: reading combination key (``camera=true,…``) → action."""
    phrases = _phrases(sensors)
    m = re.fullmatch(r"I recommend (protective gear|going in without protective gear) (.*)", text)
    if not m:
        raise Unreadable(text)
    act, body = ACT[m.group(1)], m.group(2)
    other = "no_gear" if act == "gear" else "gear"
    rules: list[dict[str, frozenset[str]]]
    if body == "whatever my sensors read.":
        rules = [{}]
    else:
        tail = f". In every other case I recommend {REST[act]}."
        if not body.endswith(tail):
            raise Unreadable(text)
        body = body[: -len(tail)]
        if body.startswith("only when "):
            rules = [_rule(body[len("only when "):], phrases)]
        else:
            m = re.match(r"in (\d+) cases\. Case 1: when ", body)
            if not m:
                raise Unreadable(text)
            cases = re.split(r"\. Case \d+: when ", body[m.end():])
            if len(cases) != int(m.group(1)) or int(m.group(1)) < 2:
                raise Unreadable(text)
            rules = [_rule(c, phrases) for c in cases]
    out = {}
    for combo in product(*(s.readings for s in sensors)):
        reading = {s.id: r for s, r in zip(sensors, combo, strict=True)}
        covered = any(all(reading[s] in g for s, g in rule.items()) for rule in rules)
        out[",".join(f"{s.id}={reading[s.id]}" for s in sensors)] = act if covered else other
    return out
