"""Derived measures, computed from raw encounter and survey rows (no database here).

Per participant (and, in the console, per condition × mission), over real missions only —
the practice mission never counts — and only buildings where a choice was made:

- compliance with gear advice  = #(choice = gear    | recommendation = gear)    / #(rec = gear)
- reliance on safe advice      = #(choice = no_gear | recommendation = no_gear) / #(rec = no_gear)
- correct decisions            = mean(participant_correct)   (gear exactly when a threat was there)
- robot accuracy               = mean(robot_correct)
- agreement when right / wrong = mean(followed | robot_correct) and mean(followed | ¬robot_correct);
  under-reliance = 1 − agreement when right, over-reliance = agreement when wrong
- injuries = #injured; mission minutes = Σ building time cost; decision time = mean/median response_ms.

A ratio with an empty denominator is missing (``None``), never 0.
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any


def ratio(num: int, den: int) -> float | None:
    return num / den if den else None


@dataclass
class Tally:
    trials: int = 0
    gear_advice: int = 0
    complied_gear: int = 0
    safe_advice: int = 0
    relied_safe: int = 0
    correct: int = 0
    robot_correct: int = 0
    robot_right_n: int = 0
    agree_right: int = 0
    robot_wrong_n: int = 0
    agree_wrong: int = 0
    injuries: int = 0
    minutes: float = 0.0
    response_ms: list[float] = field(default_factory=list)

    def add(self, e: Mapping[str, Any]) -> None:
        """Count one encounter row (practice or unchosen rows are skipped)."""
        if e.get("practice") or e.get("choice") is None:
            return
        self.trials += 1
        followed = e["choice"] == e["recommendation"]
        if e["recommendation"] == "gear":
            self.gear_advice += 1
            self.complied_gear += e["choice"] == "gear"
        else:
            self.safe_advice += 1
            self.relied_safe += e["choice"] == "no_gear"
        self.correct += bool(e.get("participant_correct"))
        if e.get("robot_correct"):
            self.robot_correct += 1
            self.robot_right_n += 1
            self.agree_right += followed
        else:
            self.robot_wrong_n += 1
            self.agree_wrong += followed
        self.injuries += bool(e.get("injured"))
        self.minutes += float(e.get("minutes") or 0.0)
        if e.get("response_ms") is not None:
            self.response_ms.append(float(e["response_ms"]))

    def measures(self) -> dict[str, Any]:
        rt = self.response_ms
        right = ratio(self.agree_right, self.robot_right_n)
        return {
            "n_trials": self.trials,
            "compliance_gear": ratio(self.complied_gear, self.gear_advice),
            "reliance_safe": ratio(self.relied_safe, self.safe_advice),
            "correct_rate": ratio(self.correct, self.trials),
            "robot_accuracy": ratio(self.robot_correct, self.trials),
            "agree_robot_right": right,
            "agree_robot_wrong": ratio(self.agree_wrong, self.robot_wrong_n),
            "under_reliance": None if right is None else 1.0 - right,
            "injuries": self.injuries,
            "mission_minutes": self.minutes,
            "mean_response_ms": statistics.fmean(rt) if rt else None,
            "median_response_ms": statistics.median(rt) if rt else None,
        }


def tally(rows: Iterable[Mapping[str, Any]]) -> Tally:
    t = Tally()
    for row in rows:
        t.add(row)
    return t


def keyed(value: float, reverse: bool, lo: float | None, hi: float | None) -> float:
    """A reverse-keyed answer x on [lo, hi] scores lo + hi − x."""
    if reverse and lo is not None and hi is not None:
        return lo + hi - value
    return value


def scale_score(values: Iterable[float], scoring: str) -> float | None:
    vals = list(values)
    if not vals:
        return None
    return float(sum(vals)) if scoring == "sum" else statistics.fmean(vals)
