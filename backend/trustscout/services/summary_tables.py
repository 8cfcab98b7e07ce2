"""The summary's tables: grouped by factor (a row per level, one for everyone), and the full
per-condition × mission table, each also as CSV.

Factor rows are means over participants with 95% CIs (``services.marginals``), the same
numbers as the plots; the per-condition table pools shares over buildings, as before.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from trustscout.services import marginals as mm
from trustscout.services.analysis import SHARES, Summary
from trustscout.services.errors import NotFound

TABLES = ("by-factor", "by-condition", "scales")
FACTOR_MEASURES = ("compliance_gear", "reliance_safe", "correct_rate", "agree_robot_wrong", "under_reliance")
CONDITION_COLUMNS = ("condition", "mission", "participants", "n_trials", "compliance_gear", "reliance_safe",
                     "correct_rate", "robot_accuracy", "agree_robot_right", "agree_robot_wrong", "under_reliance",
                     "injuries_pp", "minutes_pp", "mean_response_ms")


@dataclass(frozen=True)
class Line:
    factor: str
    level: str
    n: int
    cells: dict[str, mm.Estimate]


def measure_labels(data: Summary) -> dict[str, str]:
    out = {k: SHARES[k] for k in FACTOR_MEASURES}
    out.update({s.key: f"{s.name} ({_range(s.lo, s.hi)})" for s in data.scales})
    return out


def _range(lo: float | None, hi: float | None) -> str:
    return f"{lo:g}–{hi:g}" if lo is not None and hi is not None else "score"


def by_factor(data: Summary) -> list[list[Line]]:
    """One group per factor (its levels in design order), then the overall group."""
    keys = list(measure_labels(data))
    groups = []
    for f in data.factors:
        lines = []
        for lv in f.levels:
            present = [u for u in data.units if mm.value_at(u, f, lv, "correct_rate") is not None
                       or (not f.within and u.levels.get(f.name) == lv)]
            cells = {k: mm.estimate(mm.value_at(u, f, lv, k) for u in data.units) for k in keys}
            lines.append(Line(f.name, lv, len(present), cells))
        groups.append(lines)
    groups.append([Line("(all)", "all participants", len(data.units),
                        {k: mm.overall(data.units, k) for k in keys})])
    return groups


def csv(data: Summary, name: str) -> str:
    if name not in TABLES:
        raise NotFound(f"no table {name!r}; tables: {', '.join(TABLES)}")
    if name == "by-factor":
        keys = list(measure_labels(data))
        header = ["factor", "level", "participants"]
        for k in keys:
            header += [f"{k}_{c}" for c in ("n", "mean", "ci_low", "ci_high")]
        rows: list[list[Any]] = []
        for group in by_factor(data):
            for line in group:
                row: list[Any] = [line.factor, line.level, line.n]
                for k in keys:
                    e = line.cells[k]
                    row += [e.n, e.mean, e.low, e.high]
                rows.append(row)
        return mm.rows_csv(header, rows)
    if name == "by-condition":
        return mm.rows_csv(CONDITION_COLUMNS, ([r.get(c) for c in CONDITION_COLUMNS] for r in data.rows))
    cols = ("condition", "scale", "occasion", "n", "mean", "sd")
    return mm.rows_csv(cols, ([r[c] for c in cols] for r in data.scale_rows))
