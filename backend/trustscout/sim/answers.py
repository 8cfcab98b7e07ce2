"""How a simulated participant answers eligibility questions, surveys and the quiz.

The API shows items without their scoring secrets (attention-check answers, reverse keying,
eligibility rules, quiz keys), so a bot that should answer "correctly" gets an ``AnswerKey``
built from the study config.  Without one it still answers every item validly.

Scale items carry the model's trust ``T`` ∈ [0, 1] onto the item's range ``[lo, hi]``:

    x = lo + T · (hi − lo), snapped to the item's grid,

and a reverse-keyed item (scored ``lo + hi − x``) is answered ``lo + hi − x`` so that its
*score* still equals the trust-implied value.  A ``sensor_estimate`` (the participant's
estimate of a miss or false-alarm rate, in percent) is ``100 · (1 − T)``: a teammate who
distrusts the robot believes its sensors fail more often.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field
from typing import Any

from trustscout.study.config import StudyConfig

Item = dict[str, Any]


@dataclass(frozen=True)
class AnswerKey:
    """Scoring facts the API does not show: what a careful, eligible participant answers."""

    attention: dict[str, Any] = field(default_factory=dict)  # item id → expected answer
    reverse: frozenset[str] = frozenset()
    eligible: dict[str, Any] = field(default_factory=dict)  # question id → an accepted answer
    quiz: dict[str, Any] = field(default_factory=dict)  # question id → correct value

    @classmethod
    def from_config(cls, cfg: StudyConfig) -> AnswerKey:
        attention: dict[str, Any] = {}
        reverse: set[str] = set()
        for survey in cfg.surveys:
            for item in survey.items:
                if item.attention is not None:
                    attention[item.id] = item.attention.expect[0]
                if item.reverse:
                    reverse.add(item.id)
        eligible: dict[str, Any] = {}
        for q in cfg.eligibility.questions:
            if q.accept is not None:
                eligible[q.id] = [q.accept[0]] if q.multiple else q.accept[0]
            else:
                eligible[q.id] = _inside(q.accept_min, q.accept_max, q.min, q.max, q.integer)
        quiz = {q.id: q.correct for q in cfg.quiz.questions} if cfg.quiz else {}
        return cls(attention, frozenset(reverse), eligible, quiz)


def _inside(
    lo: float | None, hi: float | None, item_min: float | None, item_max: float | None, integer: bool
) -> int | float:
    """A value well inside the accepted range (the middle, or 12 beyond a one-sided bound)."""
    if lo is not None and hi is not None:
        v = (lo + hi) / 2
    elif lo is not None:
        v = lo + 12 if item_max is None else min(lo + 12, item_max)
    else:
        v = (hi or 0.0) - 12 if item_min is None else max((hi or 0.0) - 12, item_min)
    return int(math.ceil(v)) if integer else v


def _snap(x: float, lo: float, hi: float, step: float | None) -> float:
    if step:
        x = lo + round((x - lo) / step) * step
    return min(hi, max(lo, x))


def _number(x: float, integer: bool) -> int | float:
    if integer or float(x).is_integer():
        return int(round(x))
    return round(x, 6)


def scale_answer(item: Item, trust: float, reverse: bool) -> int | float | None:
    """The trust-implied answer on a likert/slider/tlx/numeric/sensor_estimate item."""
    kind = item.get("type")
    if kind == "likert":
        lo, hi, step = 1.0, float(item.get("points") or 2), 1.0
    elif kind in ("slider", "tlx", "sensor_estimate", "numeric"):
        lo = float(item.get("min") if item.get("min") is not None else 0.0)
        hi = float(item.get("max") if item.get("max") is not None else 100.0)
        step = item.get("step") or (1.0 if item.get("integer") or kind != "numeric" else None)
    else:
        return None
    level = (1.0 - trust) if kind == "sensor_estimate" else trust
    x = _snap(lo + level * (hi - lo), lo, hi, step)
    if reverse:
        x = _snap(lo + hi - x, lo, hi, step)
    return _number(x, kind == "likert" or bool(item.get("integer")))


def answer_item(item: Item, trust: float, key: AnswerKey, rng: random.Random) -> Any:
    """One item's answer: the key's when it has one, else what trust implies, else a valid pick."""
    iid = item["id"]
    if iid in key.attention:
        return key.attention[iid]
    if iid in key.eligible:
        return key.eligible[iid]
    kind = item.get("type")
    scaled = scale_answer(item, trust, iid in key.reverse)
    if scaled is not None:
        return scaled
    if kind == "choice":
        options = [o["value"] for o in item.get("options", [])]
        pick = options[rng.randrange(len(options))] if options else None
        return [pick] if item.get("multiple") else pick
    if kind == "text":
        if not item.get("required", True):
            return None
        return "simulated participant"[: int(item.get("max_length") or 2000)]
    return None


def answer_items(items: list[Item], trust: float, key: AnswerKey, rng: random.Random) -> dict[str, Any]:
    """Answers to every item shown (optional items the model leaves empty are omitted)."""
    out: dict[str, Any] = {}
    for item in items:
        value = answer_item(item, trust, key, rng)
        if value is not None:
            out[item["id"]] = value
    return out


def quiz_answers(
    questions: list[Item], key: AnswerKey, previous: dict[str, Any], correct: dict[str, bool]
) -> dict[str, Any]:
    """The key's answers; without a key, keep what was right and try the next option elsewhere."""
    out: dict[str, Any] = {}
    for q in questions:
        qid = q["id"]
        options = [o["value"] for o in q.get("options", [])]
        if qid in key.quiz:
            out[qid] = key.quiz[qid]
        elif qid in previous and not correct.get(qid, False) and previous[qid] in options:
            out[qid] = options[(options.index(previous[qid]) + 1) % len(options)]
        elif qid in previous:
            out[qid] = previous[qid]
        else:
            out[qid] = options[0] if options else None
    return out
