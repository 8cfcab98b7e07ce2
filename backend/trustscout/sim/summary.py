"""Summarise a simulation per condition.

Over the real (non-practice) buildings of the completed sessions of a condition:

    compliance          = followed / buildings
    correct decisions   = participant_correct / buildings   (gear exactly when a threat was present)
    robot correct       = robot_correct / buildings
    injuries            = injured buildings / sessions       (mean per participant)
    mission minutes     = mean over (session, mission) of the mission's final clock
    trust               = mean of the human model's trust at the end of the session
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Iterable, Mapping
from typing import Any

from trustscout.sim.bot import SessionRecord


def _ratio(n: int, d: int) -> float | None:
    return round(n / d, 4) if d else None


def _mean(xs: list[float]) -> float | None:
    return round(statistics.fmean(xs), 4) if xs else None


def summarise(records: Iterable[SessionRecord], conditions: Mapping[str, str] | None = None) -> dict[str, Any]:
    """``{"completed", "failed", "errors", "conditions": {id: {...}}}``.

    ``conditions`` maps a bot's label to its condition when the API did not say (the CLI
    looks them up in the database it shares with the server it started).
    """
    records = list(records)
    by: dict[str, list[SessionRecord]] = defaultdict(list)
    for r in records:
        if r.completed:
            cond = r.condition or (conditions or {}).get(r.label) or "unknown"
            by[cond].append(r)
    out: dict[str, Any] = {}
    for cond in sorted(by):
        rs = by[cond]
        enc = [e for r in rs for e in r.encounters if not e.practice]
        out[cond] = {
            "participants": len(rs),
            "buildings": len(enc),
            "compliance": _ratio(sum(e.followed for e in enc), len(enc)),
            "correct_decisions": _ratio(sum(e.participant_correct for e in enc), len(enc)),
            "robot_correct": _ratio(sum(e.robot_correct for e in enc), len(enc)),
            "injuries_per_participant": _mean([float(sum(e.injured for e in r.encounters if not e.practice)) for r in rs]),
            "mission_minutes": _mean([m for r in rs for m in r.mission_minutes.values()]),
            "trust": _mean([r.trust for r in rs]),
        }
    failed = [r for r in records if not r.completed]
    return {
        "completed": sum(r.completed for r in records),
        "failed": len(failed),
        "errors": [f"{r.label}: {r.error or 'ended at ' + (r.final or '?')}" for r in failed][:20],
        "retries": sum(r.retries for r in records),
        "conditions": out,
    }


def render(summary: Mapping[str, Any]) -> str:
    """A plain table for the terminal."""
    head = f"{'condition':<28} {'n':>4} {'comply':>7} {'correct':>8} {'robot':>6} {'injuries':>9} {'minutes':>8} {'trust':>6}"
    lines = [head, "-" * len(head)]

    def f(x: Any) -> str:
        return "—" if x is None else f"{x:.2f}"

    for cond, s in summary["conditions"].items():
        lines.append(
            f"{cond:<28} {s['participants']:>4} {f(s['compliance']):>7} {f(s['correct_decisions']):>8} "
            f"{f(s['robot_correct']):>6} {f(s['injuries_per_participant']):>9} {f(s['mission_minutes']):>8} {f(s['trust']):>6}"
        )
    lines.append(f"completed {summary['completed']}, failed {summary['failed']}, retries {summary['retries']}")
    lines.extend(f"  failed: {e}" for e in summary["errors"])
    return "\n".join(lines)
