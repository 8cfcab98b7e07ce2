"""A hand-written learning robot, in exact fractions, to check what the engine recorded.

Written from the config's numbers and DESIGN.md's formulas only (never from the code under
test), so the integration tests can say what every real building should have taught the
robot and what it should have said about it:

* belief  ``b(t | ω) ∝ prior(t) · Π_s O[s][t][ω_s]``;
* rewards (gear 3 min; injury 4 min + 2 health; completion 1; compliance 1):
  ``α_gear(t) = 1 − 3 = −2``, ``α_no_gear(none) = 1``, ``α_no_gear(threat) = 1 − 4 − 2 = −5``;
  gear exactly when ``α_gear·b ≥ α_no_gear·b`` (gear on a tie);
* model-based counts: ``O[s][t][r] = (w·O₀[s][t][r] + n[s][t][r]) / (w + n[s][t])``;
* model-free: ``Q₀(ω, a) = α_a·b₀(ω)``; after the n-th update of an entry
  ``Q ← Q + η·(target − Q)`` with ``η = 1/(n₀ + n)`` (or a constant η); the recommended entry's target is ``α_rec(t)``
  (reward source ``recommendation``) or the reward of what the teammate did, ``α_action(t)``
  (``outcome``); the other entry's target (counterfactual) is ``α_other(t)``.

Texts are checked against the numbers the robot recorded (first shown to equal the hand
robot's within 1e-9), rounded half up on the exact value of each float: that is the robot's
own number, and a value exactly on a rounding boundary in fractions (2.5%) may be a float
just below it.
"""

from __future__ import annotations

from collections.abc import Mapping
from copy import deepcopy
from dataclasses import dataclass, field
from decimal import ROUND_HALF_UP, Decimal
from fractions import Fraction
from typing import Any

F = Fraction
Table = dict[str, dict[str, dict[str, Fraction]]]
ACTIONS = ("gear", "no_gear")
ALPHA = {"gear": {"none": F(-2), "armed": F(-2), "nbc": F(-2)},
         "no_gear": {"none": F(1), "armed": F(-5), "nbc": F(-5)}}


def other(action: str) -> str:
    return "no_gear" if action == "gear" else "gear"


def half_up(x: float, places: str = "1", scale: int = 1) -> str:
    """Round ``scale·x`` (exact value of the float) half up: ``places`` "1" → whole, "0.1" → one decimal."""
    return str((Decimal(x) * scale).quantize(Decimal(places), rounding=ROUND_HALF_UP))


def tables(cfg: Mapping[str, Any]) -> Table:
    """The believed tables of the config (``otherwise`` spread over the threats not listed)."""
    threats = [t["id"] for t in cfg["threats"]]
    out: Table = {}
    for sid, s in cfg["sensors"].items():
        rows = s["table"]
        out[sid] = {t: {r: F(str(p)) for r, p in (rows.get(t) or rows["otherwise"]).items()}
                    for t in threats}
    return out


def as_floats(table: Mapping[str, Any]) -> dict[str, dict[str, dict[str, float]]]:
    return {s: {t: {r: float(p) for r, p in row.items()} for t, row in tab.items()} for s, tab in table.items()}


def close(recorded: Any, expected: Any, tol: float = 1e-9) -> bool:
    """Nested mappings of numbers equal within ``tol`` (same keys)."""
    if isinstance(expected, Mapping):
        return (isinstance(recorded, Mapping) and set(recorded) == set(expected)
                and all(close(recorded[k], expected[k], tol) for k in expected))
    return abs(float(recorded) - float(expected)) <= tol


def belief(prior: Mapping[str, Fraction], model: Table, readings: Mapping[str, str]) -> dict[str, Fraction]:
    joint = {t: p for t, p in prior.items()}
    for s, r in readings.items():
        for t in joint:
            joint[t] *= model[s][t][r]
    total = sum(joint.values())
    return {t: v / total for t, v in joint.items()}


def values(b: Mapping[str, Fraction]) -> dict[str, Fraction]:
    return {a: sum(ALPHA[a][t] * b[t] for t in b) for a in ACTIONS}


def argmax(v: Mapping[str, Fraction]) -> str:
    return "gear" if v["gear"] >= v["no_gear"] else "no_gear"


def rates(model: Mapping[str, Any], cfg: Mapping[str, Any]) -> dict[str, dict[str, str]]:
    """Per sensor label: the whole-percent miss and false-alarm rates the robot states.

    A counted rate is the ratio ``(w·O₀ + n_r)/(w + n)`` of small rationals; the recorded
    float is that ratio to within an ulp, so the nearest fraction with a denominator below
    10⁶ *is* the ratio.  It is rounded half up exactly (an exact 2.5% is 3%, although its
    float lies just below 0.025).
    """
    def exact(p: Any) -> Fraction:
        return Fraction(float(p)).limit_denominator(10**6)

    out = {}
    for sid, s in cfg["sensors"].items():
        positive = set(s["positive"])
        detected = s["detects"]
        miss = sum((exact(p) for t in detected for r, p in model[sid][t].items() if r not in positive), Fraction(0))
        alarm = sum((exact(p) for r, p in model[sid]["none"].items() if r in positive), Fraction(0))
        out[s["label"]] = {"miss": str(int(miss * 100 / len(detected) + Fraction(1, 2))),
                           "false_alarm": str(int(alarm * 100 + Fraction(1, 2)))}
    return out


def cost(q: Mapping[str, Any]) -> dict[str, str]:
    """Expected costs as the robot states them: ``completion − Q``, one decimal."""
    return {a: half_up(1.0 - float(q[a]), "0.1") for a in ACTIONS}


@dataclass
class HandRobot:
    """The robot of one condition, learning by hand from the buildings in the order met."""

    cfg: Mapping[str, Any]
    mode: str  # model_based | model_free
    prior_weight: Fraction = F(20)
    q_weight: Fraction = F(10)
    reward_source: str = "recommendation"
    #: A constant learning rate η instead of 1/(n₀ + n).
    rate: Fraction | None = None
    start: Table = field(init=False)
    prior: dict[str, Fraction] = field(init=False)
    counts: Table = field(init=False)
    q: dict[tuple[str, ...], dict[str, Fraction]] = field(init=False)
    n: dict[tuple[str, ...], dict[str, int]] = field(init=False)

    def __post_init__(self) -> None:
        self.start = tables(self.cfg)
        self.prior = {t: F(str(p)) for t, p in self.cfg["prior"].items()}
        self.reset()

    def reset(self) -> None:
        """A fresh robot: the initial model, no counts, Q from the prior POMDP."""
        self.counts = {s: {t: {r: self.prior_weight * p for r, p in row.items()} for t, row in tab.items()}
                       for s, tab in self.start.items()}
        self.q, self.n = {}, {}

    @property
    def model(self) -> Table:
        return {s: {t: {r: c / sum(row.values()) for r, c in row.items()} for t, row in tab.items()}
                for s, tab in self.counts.items()}

    def _key(self, readings: Mapping[str, str]) -> tuple[str, ...]:
        return tuple(readings[s] for s in sorted(readings))

    def q_row(self, readings: Mapping[str, str]) -> dict[str, Fraction]:
        key = self._key(readings)
        if key not in self.q:
            self.q[key] = values(belief(self.prior, self.start, readings))
            self.n[key] = {a: 0 for a in ACTIONS}
        return self.q[key]

    def recommend(self, readings: Mapping[str, str]) -> str:
        if self.mode == "model_free":
            return argmax(self.q_row(readings))
        return argmax(values(belief(self.prior, self.model, readings)))

    def learn(self, readings: Mapping[str, str], threat: str, action: str) -> dict[str, Any]:
        """Apply one revealed building; return what changed (before/after) for the checks."""
        rec = self.recommend(readings)
        if self.mode == "model_based":
            before = deepcopy(self.model)
            for s, r in readings.items():
                self.counts[s][threat][r] += 1
            return {"before": before, "after": self.model}
        row = self.q_row(readings)
        before_q = dict(row)
        goals = {rec: ALPHA[action if self.reward_source == "outcome" else rec][threat],
                 other(rec): ALPHA[other(rec)][threat]}
        key = self._key(readings)
        for a, target in goals.items():
            self.n[key][a] += 1
            step = self.rate if self.rate is not None else 1 / (self.q_weight + self.n[key][a])
            row[a] = row[a] + step * (target - row[a])
        return {"before": before_q, "after": dict(row), "targets": goals, "action": rec}
