"""Choosing a participant's cell from the current counts (pure; the service owns locking).

Balanced: the least-filled cell, counting sessions completed or in progress (abandoned,
declined, screened-out and withdrawn sessions free their slot); ties are broken by a
uniform draw ``u ∈ [0, 1)`` over the tied cells in config order, so the choice is
reproducible from the recorded inputs.  Random: a uniform draw over all cells.  Fixed:
the configured cell.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Choice:
    cell_id: str
    inputs: dict[str, Any]


class AssignmentError(ValueError):
    pass


def choose_cell(
    strategy: str, cell_ids: Sequence[str], counts: Mapping[str, int], u: float,
    fixed: str | None = None,
) -> Choice:
    if not cell_ids:
        raise AssignmentError("the study has no conditions")
    if not 0.0 <= u < 1.0:
        raise AssignmentError(f"the draw must lie in [0, 1), got {u}")
    full = {c: int(counts.get(c, 0)) for c in cell_ids}
    if strategy == "fixed":
        if fixed not in full:
            raise AssignmentError(f"fixed condition {fixed!r} is not a condition of this study")
        return Choice(fixed, {"counts": full, "fixed": fixed})
    if strategy == "random":
        pick = cell_ids[int(u * len(cell_ids))]
        return Choice(pick, {"counts": full, "u": u})
    if strategy == "balanced":
        low = min(full.values())
        tied = [c for c in cell_ids if full[c] == low]
        pick = tied[int(u * len(tied))]
        return Choice(pick, {"counts": full, "tied": tied, "u": u})
    raise AssignmentError(f"unknown assignment strategy {strategy!r}")
