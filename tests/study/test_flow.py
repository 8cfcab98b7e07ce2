"""The participant state machine: one table; illegal steps raise and change nothing."""

from __future__ import annotations

from dataclasses import replace

import pytest
from tests.conftest import CONFIGS

from trustscout.study.config import load_file
from trustscout.study.flow import TABLE, TERMINAL, IllegalStep, Phase, Plan, Position, fire, start

P = Phase


def plan(**changes: object) -> Plan:
    base = Plan(eligibility=True, pre=("demo",), quiz=True, mission_sizes=(2, 3), practice=True,
                after_practice=(), post_mission=("trust", "tlx"), post=("final",), directed=False,
                predict_every=None, predict_in_practice=False, probes=False)
    return replace(base, **changes)  # type: ignore[arg-type]


def walk(pl: Plan, events: list[str]) -> list[Position]:
    pos = start(pl)
    out = [pos]
    for e in events:
        pos = fire(pl, pos, e)
        out.append(pos)
    return out


def test_the_happy_path_visits_every_phase_in_order() -> None:
    pl = plan()
    events = (["eligible", "accept", "done", "done", "pass", "done"]
              + ["chosen", "next", "chosen", "mission_done"]          # practice: 2 buildings, no surveys
              + ["done", "chosen", "next", "chosen", "next", "chosen", "mission_done", "next", "done"]
              + ["done", "done"])
    phases = [p.phase for p in walk(pl, events)]
    assert phases[:7] == [P.ELIGIBILITY, P.CONSENT, P.PRE_SURVEY, P.INSTRUCTIONS, P.QUIZ,
                          P.MISSION_INTRO, P.ENCOUNTER]
    # after practice (no after-practice surveys) the next mission starts directly
    assert phases[10] == P.MISSION_INTRO and walk(pl, events)[10].mission == 1
    assert phases[-4:] == [P.MISSION_SURVEY, P.POST_SURVEY, P.DEBRIEF, P.COMPLETION]


def test_an_illegal_event_raises_and_leaves_the_position_unchanged() -> None:
    pl = plan()
    pos = start(pl)
    frozen = pos
    with pytest.raises(IllegalStep):
        fire(pl, pos, "chosen")
    assert pos == frozen and pos.phase == P.ELIGIBILITY


def test_every_non_terminal_phase_can_withdraw_or_expire_and_terminals_accept_nothing() -> None:
    pl = plan()
    for phase in TABLE:
        assert fire(pl, Position(phase), "withdraw").phase == P.WITHDRAWN
        assert fire(pl, Position(phase), "expire").phase == P.EXPIRED
    for phase in TERMINAL:
        with pytest.raises(IllegalStep):
            fire(pl, Position(phase), "withdraw")


def test_empty_phases_are_passed_through() -> None:
    pl = plan(eligibility=False, pre=(), quiz=False)
    assert start(pl).phase == P.CONSENT
    assert fire(pl, start(pl), "accept").phase == P.INSTRUCTIONS
    assert fire(pl, Position(P.INSTRUCTIONS), "done").phase == P.MISSION_INTRO


def test_quiz_retries_count_attempts_and_a_final_failure_can_screen_out() -> None:
    pl = plan()
    q = Position(P.QUIZ)
    assert fire(pl, q, "retry") == replace(q, quiz_attempt=1)
    assert fire(pl, q, "fail_out").phase == P.SCREENED_OUT
    assert fire(pl, q, "fail").phase == P.MISSION_INTRO


def test_directed_routes_ask_for_a_move_from_the_second_building_on() -> None:
    pl = plan(directed=True)
    first = fire(pl, Position(P.MISSION_INTRO, mission=1), "done")
    assert first.phase == P.ENCOUNTER and first.building == 0
    second = fire(pl, replace(first, phase=P.OUTCOME), "next")
    assert second.phase == P.MOVE and second.building == 1


def test_predictions_come_before_every_kth_report_and_not_in_practice_unless_asked() -> None:
    pl = plan(predict_every=2)
    assert [pl.predicts(1, b) for b in range(4)] == [False, True, False, True]
    assert not pl.predicts(0, 1)
    assert plan(predict_every=1, predict_in_practice=True).predicts(0, 0)


def test_the_demo_plan_matches_its_config() -> None:
    pl = Plan.of(load_file(CONFIGS / "demo.yaml"))
    assert pl.mission_sizes == (3, 6, 6) and pl.practice
    assert pl.pre == ("demographics",) and pl.post_mission == ("trust", "workload")
    assert pl.probes and pl.quiz and pl.eligibility
