"""The console summary's one heavy read: encounter counts summed in the database, one row
per session × real mission, instead of every encounter row into Python.

The sums are exactly what ``export.measures.Tally.add`` counts (only buildings where a
choice was made; a missing ``robot_correct``, ``participant_correct`` or ``injured`` counts
as false; advice that is not "gear" is safe advice), so ``Tally`` measures follow from them.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from sqlalchemy import case, func, select
from sqlalchemy.orm import Session as DbSession

from trustscout.store.export_reads import Scope
from trustscout.store.models import Encounter as E
from trustscout.store.models import Session


def _count(*conditions: Any) -> Any:
    return func.coalesce(func.sum(case((E.choice.is_not(None) & _all(*conditions), 1), else_=0)), 0)


def _all(*conditions: Any) -> Any:
    out = conditions[0] if conditions else E.choice.is_not(None)
    for c in conditions[1:]:
        out = out & c
    return out


def encounter_sums(s: DbSession, scope: Scope) -> Iterator[dict[str, Any]]:
    """Per session and real mission (ascending): the counts of a ``Tally``, the summed and
    counted response times, and the trial index of the robot's first wrong advice."""
    chosen = E.choice.is_not(None)
    gear = func.coalesce(E.recommendation, "") == "gear"
    right = E.robot_correct.is_(True)
    followed = E.choice == E.recommendation
    stmt = (
        select(
            E.session_id, E.mission_index,
            _count(chosen).label("trials"),
            _count(gear).label("gear_advice"),
            _count(gear, E.choice == "gear").label("complied_gear"),
            _count(~gear).label("safe_advice"),
            _count(~gear, E.choice == "no_gear").label("relied_safe"),
            _count(E.participant_correct.is_(True)).label("correct"),
            _count(right).label("robot_right_n"),
            _count(right, followed).label("agree_right"),
            _count(~right).label("robot_wrong_n"),
            _count(~right, followed).label("agree_wrong"),
            _count(E.injured.is_(True)).label("injuries"),
            func.coalesce(func.sum(case((chosen, func.coalesce(E.minutes, 0.0)), else_=0.0)), 0.0).label("minutes"),
            func.sum(case((chosen, E.response_ms), else_=None)).label("rt_sum"),
            func.count(case((chosen, E.response_ms), else_=None)).label("rt_n"),
            func.min(case((chosen & ~right, E.trial_index), else_=None)).label("first_error"),
        )
        .join(Session, Session.id == E.session_id)
        .where(scope.where(), E.practice.is_(False))
        .group_by(E.session_id, E.mission_index)
        .order_by(E.session_id, E.mission_index)
    )
    result = s.execute(stmt)
    keys = list(result.keys())
    for row in result:
        yield dict(zip(keys, row, strict=True))
