"""A CONSORT-style participant-flow diagram from (stage, parent, count) rows.

The main column is the path from the root through, at each stage, the child most people
go on to (see ``_spine``); every other child is a branch drawn to
the right of the arrow it leaves (withdrawn, expired, failed checks, exclusion rules, …),
and a branch's own children further right.

``from_flow_table`` is only an adapter from today's flat ``services.console.flow`` list of
(label, count); the flow service will return the triples itself.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

from matplotlib.figure import Figure
from matplotlib.patches import FancyBboxPatch

from trustscout.services import figure_layout as fl

Row = tuple[str, str | None, int]


def _children(rows: Sequence[Row]) -> dict[str | None, list[str]]:
    out: dict[str | None, list[str]] = {}
    for stage, parent, _ in rows:
        out.setdefault(parent, []).append(stage)
    return out


def _spine(parent: str, children: list[str], counts: dict[str, int], kids: dict[str | None, list[str]]) -> str | None:
    """The child the main column continues to: the one most people go on to (ties: one with
    stages of its own, then the last listed), if at least half of the parent's people do;
    an exclusion ("excluded…") never.  Otherwise the main column ends here and every child
    is a branch."""
    candidates = [c for c in children if not c.lower().startswith("excluded")]
    if not candidates:
        return None
    best = max(reversed(candidates), key=lambda c: (counts[c], bool(kids.get(c))))
    return best if 2 * counts[best] >= counts[parent] else None


def layout(rows: Sequence[Row]) -> dict[str, tuple[int, int]]:
    """Stage → (column, row): column 0 is the main path, rows count down the page."""
    kids = _children(rows)

    counts = {stage: n for stage, _, n in rows}
    place: dict[str, tuple[int, int]] = {}
    cursor = [0]

    def visit(stage: str, col: int) -> None:
        place[stage] = (col, cursor[0])
        cursor[0] += 1
        children = kids.get(stage, [])
        if not children:
            return
        spine = _spine(stage, children, counts, kids) if col == 0 else None
        for c in children:
            if c != spine:
                visit(c, col + 1)
        if spine is not None:
            visit(spine, col)

    for root in kids.get(None, []):
        visit(root, 0)
    return place


BOX_W, COL_W, ROW_H = 2.5, 3.1, 0.62


def flow_figure(rows: Sequence[Row]) -> Figure:
    place = layout(rows)
    counts = {stage: n for stage, _, n in rows}
    parents = {stage: parent for stage, parent, _ in rows}
    cols = max((c for c, _ in place.values()), default=0) + 1
    n_rows = max((r for _, r in place.values()), default=0) + 1
    fig = fl.new_figure(COL_W * cols + 0.6, ROW_H * n_rows + 0.6)
    ax = fig.subplots()
    ax.set_axis_off()
    ax.set_xlim(-0.2, COL_W * cols)
    ax.set_ylim(-(n_rows - 0.4), 0.6)

    def centre(stage: str) -> tuple[float, float]:
        c, r = place[stage]
        return c * COL_W + BOX_W / 2, -r

    arrow = {"arrowstyle": "-|>", "color": "#444444", "linewidth": 0.9, "shrinkA": 0, "shrinkB": 0}
    for stage, (col, _) in place.items():
        x, y = centre(stage)
        main = col == 0
        ax.add_patch(FancyBboxPatch((x - BOX_W / 2, y - 0.26), BOX_W, 0.52, boxstyle="round,pad=0.02",
                                    facecolor="#eef4fb" if main else "#fbf3e6", edgecolor="#4a6a8a" if main else "#a07a3a",
                                    linewidth=0.9))
        ax.text(x, y, f"{textwrap.shorten(stage, 40)}\nn = {counts[stage]}", ha="center", va="center",
                fontsize=fl.FONT, fontweight="bold" if main else "normal")
        parent = parents.get(stage)
        if parent is None or parent not in place:
            continue
        px, py = centre(parent)
        if place[parent][0] == col:  # next stage below on the same column
            ax.annotate("", (x, y + 0.26), (px, py - 0.26), arrowprops=arrow)
        else:  # a branch: from the parent's column at this row, to the box's left edge
            ax.plot([px, px], [py - 0.26, y], color="#444444", linewidth=0.9)
            ax.annotate("", (x - BOX_W / 2, y), (px, y), arrowprops=arrow)
    return fig


# --- adapter: today's flat flow table → (stage, parent, count); replaced at merge ---------------

_PARENT = {
    "screened out: ineligible": "arrived",
    "eligible": "arrived",
    "declined consent": "eligible",
    "consented": "eligible",
    "turned away: study full": "consented",
    "assigned a condition": "consented",
    "screened out: failed checks": "assigned a condition",
    "in progress": "assigned a condition",
    "abandoned (idle timeout)": "assigned a condition",
    "withdrawn": "assigned a condition",
    "completed": "assigned a condition",
}


def from_flow_table(table: Sequence[tuple[str, int]]) -> list[Row]:
    """``services.console.flow`` (label, count) rows as a tree; exclusion rules hang off
    'completed', anything unknown off the first stage."""
    if not table:
        return []
    root = table[0][0]
    known = {label for label, _ in table}
    out: list[Row] = []
    for label, n in table:
        if label == root:
            out.append((label, None, n))
        elif label.startswith("excluded by rule") and "completed" in known:
            out.append((label, "completed", n))
        else:
            parent = _PARENT.get(label, root)
            out.append((label, parent if parent in known else root, n))
    return out
