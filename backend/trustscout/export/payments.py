"""Payments: identified, written apart from the research archive, never inside it.

Three lists, each as Prolific's bulk tools take them (no header row):

- ``bonus``: ``PID,amount`` per line, Prolific's bulk-bonus format; amount in the study's
  bonus currency, two decimals, ``base + per_correct_decision · #correct +
  per_uninjured_building · #uninjured``, capped at ``maximum``, over real-mission buildings of
  completed sessions; zero amounts are left out;
- ``approve``: one id per line — completed sessions, and those withdrawn at the debrief
  (the debrief promises they are still paid);
- ``screen_out``: one id per line — sessions screened out (ineligible or failed checks;
  Prolific's "screened out" submissions);
- ``return``: one id per line — sessions that declined consent, or were turned away because
  the study was full: Prolific expects these submissions to be returned, neither paid nor
  screened out.

Test and simulated sessions are never listed.
"""

from __future__ import annotations

from collections.abc import Iterator
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path

from trustscout.errors import NotFound
from trustscout.store import export_reads as reads
from trustscout.store.database import Database
from trustscout.study.versions import config_for

LISTS = ("bonus", "approve", "screen_out", "return")


def _cent(x: float) -> Decimal:
    return Decimal(str(x)).quantize(Decimal("0.01"), rounding=ROUND_HALF_UP)


def lists(db: Database, slug: str) -> dict[str, list[tuple[str, ...]]]:
    out: dict[str, list[tuple[str, ...]]] = {name: [] for name in LISTS}
    with db.read() as s:
        study = reads.study_by_slug(s, slug)
        if study is None:
            raise NotFound(f"no study {slug!r}")
        configs = {v.id: config_for(v.content_hash, lambda v=v: v.config_json)[0] for v in reads.versions(s, study.id)}
        people = reads.payees(s, study.id)
        scope = reads.Scope(study.id, include_withdrawn=True)
        wanted = {p["session_id"] for p in people if p["status"] == "completed"}
        correct: dict[int, int] = {}
        safe: dict[int, int] = {}
        for e in reads.encounter_measures(s, scope):
            sid = e["session_id"]
            if sid in wanted and not e["practice"] and e["choice"] is not None:
                correct[sid] = correct.get(sid, 0) + bool(e["participant_correct"])
                safe[sid] = safe.get(sid, 0) + (not e["injured"])
    for p in people:
        pid, status = p["external_id"], p["status"]
        at_debrief = (p["flags"] or {}).get("withdrawn_at_phase") == "debrief"
        if status == "completed" or (status == "withdrawn" and at_debrief):
            out["approve"].append((pid,))
        full = status == "screened_out" and (p["flags"] or {}).get("reason") == "full"
        if status == "screened_out" and not full:
            out["screen_out"].append((pid,))
        if status == "declined" or full:
            out["return"].append((pid,))
        bonus = configs[p["version_id"]].bonus
        if status == "completed" and bonus is not None:
            sid = p["session_id"]
            amount = bonus.base + bonus.per_correct_decision * correct.get(sid, 0) + bonus.per_uninjured_building * safe.get(sid, 0)
            if bonus.maximum is not None:
                amount = min(amount, bonus.maximum)
            if _cent(amount) > 0:
                out["bonus"].append((pid, f"{_cent(amount):.2f}"))
    return out


def _lines(rows: list[tuple[str, ...]]) -> Iterator[str]:
    for r in rows:
        yield ",".join(r) + "\n"


def payments_csv(db: Database, slug: str, which: str = "bonus") -> bytes:
    if which not in LISTS:
        raise NotFound(f"no list {which!r}; lists: {', '.join(LISTS)}")
    return "".join(_lines(lists(db, slug)[which])).encode("utf-8")


def write_payments(db: Database, slug: str, out: Path) -> dict[str, Path]:
    """``out`` gets the bonus lines; ``<stem>.<list>.txt`` beside it for each other list."""
    data = lists(db, slug)
    paths = {"bonus": out, **{name: out.with_name(f"{out.stem}.{name}.txt") for name in LISTS if name != "bonus"}}
    for name, path in paths.items():
        path.write_text("".join(_lines(data[name])), encoding="utf-8")
    return paths
