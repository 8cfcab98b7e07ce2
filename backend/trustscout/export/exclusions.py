"""Exclusion rules from the study config, applied to one participant's raw facts.

Rules flag, they never delete: every participant stays in every table with a boolean per
rule and ``excluded`` = any rule.  The facts come from the raw rows:

- ``failed_attention_checks``: attention items answered wrongly > ``max_failures``;
- ``failed_manipulation_checks``: the same for manipulation-check items;
- ``quiz_failed``: the last quiz attempt did not pass;
- ``idle_longer_than``: the longest gap between two accepted submissions (arrival counts)
  exceeds ``seconds``;
- ``incomplete``: the session did not reach completion.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from trustscout.study.config.recruitment import ExclusionCfg


@dataclass
class Facts:
    status: str = "in_progress"
    attention_failures: int = 0
    manipulation_failures: int = 0
    quiz_passed: bool | None = None
    max_idle_s: float = 0.0
    _last: datetime | None = None

    def activity(self, at: datetime) -> None:
        if self._last is not None:
            self.max_idle_s = max(self.max_idle_s, (at - self._last).total_seconds())
        self._last = at


def applies(rule: ExclusionCfg, f: Facts) -> bool:
    if rule.rule == "failed_attention_checks":
        return f.attention_failures > rule.max_failures
    if rule.rule == "failed_manipulation_checks":
        return f.manipulation_failures > rule.max_failures
    if rule.rule == "quiz_failed":
        return f.quiz_passed is False
    if rule.rule == "idle_longer_than":
        return f.max_idle_s > float(rule.seconds or 0.0)
    return f.status != "completed"  # incomplete


def flags(rules: list[ExclusionCfg], all_ids: list[str], f: Facts) -> dict[str, bool | None]:
    """``excl_<id>`` for every rule of the study (None where this version lacks the rule)."""
    mine = {r.id: applies(r, f) for r in rules}
    out: dict[str, bool | None] = {f"excl_{i}": mine.get(i) for i in all_ids}
    out["excluded"] = any(mine.values())
    return out
