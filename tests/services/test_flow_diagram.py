"""The CONSORT diagram: the main line runs down one column, branches hang to its right, and
every stage's box shows its count without two boxes' texts overlapping."""

from __future__ import annotations

from trustscout.export.flow import MAIN, flow_rows
from trustscout.services.flow_diagram import flow_figure, layout

TREE = [
    ("arrived", None, 120),
    ("ineligible", "arrived", 8),
    ("eligible", "arrived", 112),
    ("declined consent", "eligible", 2),
    ("consented", "eligible", 110),
    ("withdrawn", "consented", 4),
    ("expired", "consented", 6),
    ("completed", "consented", 100),
    ("excluded", "completed", 7),
    ("failed attention check", "excluded", 5),
    ("idle too long", "excluded", 2),
]
TREE_MAIN = {"arrived", "eligible", "consented", "completed"}


def _main_line(rows, main=MAIN) -> list[str]:  # type: ignore[no-untyped-def]
    place = layout(rows, main)
    return [rows[i][0] for i, (col, _) in sorted(place.items(), key=lambda kv: kv[1][1]) if col == 0]


def test_the_main_path_is_one_column_and_every_branch_sits_right_of_its_parent() -> None:
    place = layout(TREE, TREE_MAIN)
    assert _main_line(TREE, TREE_MAIN) == ["arrived", "eligible", "consented", "completed"]
    index = {s: i for i, (s, _, _) in enumerate(TREE)}
    for i, (stage, parent, _) in enumerate(TREE):
        if stage in ("ineligible", "declined consent", "withdrawn", "expired", "excluded"):
            assert place[i][0] == 1, stage
            assert place[index[parent]][1] < place[i][1], f"{stage} drawn above its parent"
    # a branch's own branches (the rules under "excluded") sit one column further right
    assert place[index["failed attention check"]][0] == place[index["idle too long"]][0] == 2
    assert len({row for _, row in place.values()}) == len(TREE), "two boxes on one row"


def _facts(n: int, **fact: object) -> list[dict[str, object]]:
    base = {"status": "completed", "flags": {}, "position": None, "consented": True, "assigned": True,
            "started": True, "declined": False}
    return [{**base, **fact} for _ in range(n)]


def test_a_branch_name_repeated_under_two_stages_gets_two_boxes_and_the_main_line_ends_at_included() -> None:
    # Most sessions still in progress: the main line must still run on to completed and included.
    facts = (_facts(3) + _facts(9, status="in_progress") + _facts(2, status="withdrawn")
             + _facts(1, status="withdrawn", started=False) + _facts(1, status="expired", started=False))
    rows = [tuple(r) for r in flow_rows(facts, ["quiz"], {"quiz": 1}, 2)]
    assert [r[0] for r in rows].count("withdrawn") == 2
    assert _main_line(rows) == list(MAIN)
    fig = flow_figure(rows)
    fig.canvas.draw()
    texts = [t.get_text() for t in fig.axes[0].texts if t.get_text()]
    assert len(texts) == len(rows), "a repeated branch name was drawn once"
    assert sorted(t.split("n = ")[1] for t in texts) == sorted(str(n) for _, _, n in rows)


def test_the_drawn_boxes_show_every_count_and_do_not_overlap() -> None:
    fig = flow_figure(TREE, TREE_MAIN)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = [t for t in fig.axes[0].texts if t.get_text()]
    assert sorted(t.get_text().split("n = ")[1] for t in texts) == sorted(str(n) for _, _, n in TREE)
    boxes = [t.get_window_extent(renderer) for t in texts]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), "two stages' labels overlap"


def test_with_no_one_yet_the_main_path_still_runs_through_every_stage() -> None:
    rows = [tuple(r) for r in flow_rows([], ["idle"], {"idle": 0}, 0)]
    assert _main_line(rows) == list(MAIN)
