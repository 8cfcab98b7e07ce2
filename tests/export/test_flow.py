"""The CONSORT rows from sessions' facts (pure): every session counted once, counts monotone."""

from __future__ import annotations

from typing import Any

from trustscout.export.flow import MAIN, FlowRow, flow_rows


def fact(status: str, *, phase: str = "encounter", consented: bool = False, declined: bool = False,
         assigned: bool = False, started: bool = False, **flags: Any) -> dict[str, Any]:
    return {"status": status, "position": {"phase": phase}, "flags": flags, "consented": consented,
            "declined": declined, "assigned": assigned, "started": started}


IN = {"consented": True, "assigned": True}


def test_each_session_leaves_the_main_line_once_where_it_stood() -> None:
    facts = [
        fact("screened_out", phase="screened_out", reason="full"),                 # full at arrival
        fact("withdrawn", phase="withdrawn", withdrawn_at_phase="consent"),        # left on the consent page
        fact("expired", phase="expired", expired_at_phase="eligibility"),         # idle at eligibility
        fact("declined", phase="declined", declined=True),
        fact("screened_out", phase="screened_out", consented=True, reason="full"),  # full at consent
        fact("in_progress", phase="quiz", **IN),
        fact("completed", phase="completion", started=True, **IN),
        fact("completed", phase="completion", started=True, **IN),
    ]
    rows = flow_rows(facts, ["attention"], {"attention": 1}, included=1)
    assert rows == [
        FlowRow("arrived", None, 8),
        FlowRow("study full", "arrived", 1),
        FlowRow("expired (idle timeout)", "arrived", 1),
        FlowRow("eligible", "arrived", 6),
        FlowRow("declined consent", "eligible", 1),
        FlowRow("withdrawn", "eligible", 1),
        FlowRow("consented", "eligible", 4),
        FlowRow("study full", "consented", 1),
        FlowRow("assigned", "consented", 3),
        FlowRow("in progress", "assigned", 1),
        FlowRow("started first mission", "assigned", 2),
        FlowRow("completed", "started first mission", 2),
        FlowRow("excluded by rule 'attention'", "completed", 1),
        FlowRow("included in analysis", "completed", 1),
    ]
    by_stage = {r.stage: r.count for r in rows if not r.branch}
    assert [by_stage[s] for s in MAIN] == sorted(by_stage.values(), reverse=True)
    # Each main-line stage = the next stage + the branches leaving it.
    for stage, after in zip(MAIN[:-2], MAIN[1:-1], strict=True):
        assert by_stage[stage] == by_stage[after] + sum(r.count for r in rows if r.branch and r.parent == stage)


def test_a_session_assigned_at_arrival_before_this_rule_counts_as_assigned_only_once_it_consented() -> None:
    old = [fact("declined", phase="declined", declined=True, assigned=True),
           fact("expired", phase="eligibility", assigned=True)]
    rows = {(r.stage, r.parent): r.count for r in flow_rows(old, [], {}, included=0)}
    assert rows[("assigned", "consented")] == 0
    assert rows[("declined consent", "eligible")] == 1 and rows[("expired (idle timeout)", "arrived")] == 1


def test_an_empty_study_has_the_whole_main_line_at_zero_and_every_rule_listed() -> None:
    rows = flow_rows([], ["attention", "idle"], {}, included=0)
    assert [r.stage for r in rows if not r.branch] == list(MAIN)
    assert [r for r in rows if r.branch] == [FlowRow("excluded by rule 'attention'", "completed", 0),
                                             FlowRow("excluded by rule 'idle'", "completed", 0)]
