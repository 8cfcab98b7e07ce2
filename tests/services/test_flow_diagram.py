"""The CONSORT diagram: the main path runs down one column, branches hang to its right, and
every stage's box shows its count without two boxes' texts overlapping."""

from __future__ import annotations

from trustscout.services.flow_diagram import flow_figure, from_flow_table, layout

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


def test_the_main_path_is_one_column_and_every_branch_sits_right_of_its_parent() -> None:
    place = layout(TREE)
    main = [s for s, (col, _) in sorted(place.items(), key=lambda kv: kv[1][1]) if col == 0]
    assert main == ["arrived", "eligible", "consented", "completed"]
    parents = {s: p for s, p, _ in TREE}
    for stage in ("ineligible", "declined consent", "withdrawn", "expired", "excluded"):
        assert place[stage][0] == 1, stage
        assert place[parents[stage]][1] < place[stage][1], f"{stage} drawn above its parent"
    # a branch's own branches (the rules under "excluded") sit one column further right
    assert place["failed attention check"][0] == place["idle too long"][0] == 2
    assert len({row for _, row in place.values()}) == len(TREE), "two boxes on one row"


def test_the_drawn_boxes_show_every_count_and_do_not_overlap() -> None:
    fig = flow_figure(TREE)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = [t for t in fig.axes[0].texts if t.get_text()]
    assert sorted(t.get_text().split("n = ")[1] for t in texts) == sorted(str(n) for _, _, n in TREE)
    boxes = [t.get_window_extent(renderer) for t in texts]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), "two stages' labels overlap"


def test_todays_flat_flow_table_becomes_a_tree_with_exclusions_under_completed() -> None:
    table = [("arrived", 10), ("screened out: ineligible", 1), ("eligible", 9), ("declined consent", 1),
             ("consented", 8), ("assigned a condition", 8), ("withdrawn", 1), ("completed", 7),
             ("excluded by rule 'quiz'", 2)]
    rows = from_flow_table(table)
    parent = {s: p for s, p, _ in rows}
    assert parent["arrived"] is None
    assert parent["eligible"] == "arrived" and parent["consented"] == "eligible"
    assert parent["withdrawn"] == "assigned a condition"
    assert parent["excluded by rule 'quiz'"] == "completed"
    main = [s for s, (col, _) in sorted(layout(rows).items(), key=lambda kv: kv[1][1]) if col == 0]
    assert main[-1] == "completed", "the exclusion rule must hang off 'completed', not continue the main path"


def test_with_no_one_yet_the_main_path_still_runs_through_the_stages_that_lead_on() -> None:
    table = [("arrived", 0), ("screened out: ineligible", 0), ("eligible", 0), ("declined consent", 0),
             ("consented", 0), ("assigned a condition", 0), ("turned away: study full", 0), ("withdrawn", 0),
             ("completed", 0), ("excluded by rule 'idle'", 0)]
    main = [s for s, (col, _) in sorted(layout(from_flow_table(table)).items(), key=lambda kv: kv[1][1]) if col == 0]
    assert main == ["arrived", "eligible", "consented", "assigned a condition", "completed"]
