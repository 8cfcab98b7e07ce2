"""The robot a participant meets in each mission, and the records of one building (pure).

Shared by the participant flow and by replay, so a replay re-runs exactly the code that
produced the data.  Seeds: the robot of mission ``m`` starts from
``SeedSequence([robot_seed, m])`` (one robot seed per participant, recorded); the world
uses the study version's world seed only.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from trustscout.domain.canonical import digest
from trustscout.domain.robot import Assessment, OutcomeReport, Robot
from trustscout.domain.sensors import ObservationModel
from trustscout.study.config.design import Cell
from trustscout.study.config.schema import StudyConfig
from trustscout.study.encounter import Shown
from trustscout.study.flow import Plan
from trustscout.study.robot_factory import RobotSetup, per_config, robot_setup

LEARNING_TEMPLATES = frozenset({"learned_update", "data", "matched_model", "Q", "Q_belief",
                                "Q_readings", "learned"})


def mission_levels(cfg: StudyConfig, plan: Plan, cell: Cell | None, mission_index: int) -> dict[str, str]:
    """Practice: the study's practice levels (identical in every condition); else the cell's."""
    if plan.is_practice(mission_index) or cell is None:
        return dict(cfg.practice_levels)
    return cell.levels_for_mission(mission_index - (1 if plan.practice else 0))


def setup_for(cfg: StudyConfig, levels: Mapping[str, str]) -> RobotSetup:
    key = ("setup", tuple(sorted(levels.items())))
    return per_config(cfg, key, lambda: robot_setup(cfg, levels))


def mission_seed(robot_seed: int, mission_index: int) -> int:
    return int(np.random.SeedSequence([robot_seed, mission_index]).generate_state(1)[0])


def start_state(
    cfg: StudyConfig, plan: Plan, setup: RobotSetup, robot_seed: int, mission_index: int,
    carried: Mapping[str, Any] | None,
) -> dict[str, Any]:
    """A fresh robot, or (``across_missions``, real missions after the first) the carried one.

    The practice robot is always fresh and is never carried into the real missions.
    """
    if carried is not None and cfg.carry_over == "across_missions" and not plan.is_practice(mission_index):
        return Robot.restore(setup.spec, carried).state()
    return Robot.fresh(setup.spec, mission_seed(robot_seed, mission_index)).state()


def _floats(mapping: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (float(v) if isinstance(v, int | float) and not isinstance(v, bool) else v)
            for k, v in mapping.items()}


def assessment_record(setup: RobotSetup, a: Assessment, shown: Shown, building_id: str) -> dict[str, Any]:
    """Everything the robot produced before the participant saw it (JSON-ready)."""
    on_demand = {t: a.explanations[t] for t in setup.on_demand if t in a.explanations}
    return {
        "building_id": building_id,
        "readings": dict(a.readings),
        "belief": _floats(a.belief),
        "values": _floats(a.values),
        "components": {act: _floats(c) for act, c in a.decision.components.items()},
        "model": _jsonable(dict(a.model)),
        "recommendation": a.recommendation,
        "tie": bool(a.decision.tie),
        "shown_ids": list(shown.ids),
        "shown_texts": list(shown.texts),
        "on_demand": on_demand,
        "state_digest": a.state_digest,
    }


def outcome_record(report: OutcomeReport, after: Shown, state_digest_after: str) -> dict[str, Any]:
    o = report.outcome
    return {
        "threat": report.threat,
        "injured": bool(o.injured),
        "minutes": float(o.minutes),
        "health_lost": float(o.health_lost),
        "reward": _floats(o.reward),
        "robot_correct": bool(report.robot_correct),
        "followed": bool(report.followed),
        "participant_correct": bool(report.participant_correct),
        "after_ids": list(after.ids),
        "after_texts": list(after.texts),
        "state_digest_after": state_digest_after,
    }


def record_digest(record: Mapping[str, Any]) -> str:
    return digest(dict(record))


def learning_update(report: OutcomeReport) -> dict[str, Any] | None:
    """The learning robot's update, when the robot reports one (``OutcomeReport.update``)."""
    update = getattr(report, "update", None)
    if update is None:
        return None
    if hasattr(update, "to_json"):
        return _jsonable(update.to_json())
    if isinstance(update, Mapping):
        return _jsonable(dict(update))
    return {"value": _jsonable(update)}


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if hasattr(value, "__dataclass_fields__"):
        return _jsonable({f: getattr(value, f) for f in value.__dataclass_fields__})
    return value


def probe_triggers(
    cfg: StudyConfig, plan: Plan, mission_index: int, building: int, robot_correct: bool,
    after_ids: tuple[str, ...] | list[str],
) -> list[str]:
    """Why a trust probe follows this building: ``every_k``, ``robot_error``, ``learning``.

    ``learning`` is the event "a learning explanation was shown" (after the outcome), not
    "the robot learned": a learning robot learns at every building, and a probe after each
    one would be a different study from the one configured.
    """
    probes = cfg.flow.probes
    if probes is None or (plan.is_practice(mission_index) and not probes.in_practice):
        return []
    out = []
    if probes.every and (building + 1) % probes.every == 0:
        out.append("every_k")
    if "robot_error" in probes.after and not robot_correct:
        out.append("robot_error")
    if "learning" in probes.after and any(t in LEARNING_TEMPLATES for t in after_ids):
        out.append("learning")
    return out


def reliability(model: ObservationModel, sensor_id: str, measure: str) -> float:
    """Percent: miss = mean over detected threats of P(negative reading | t); false alarm = P(positive | none)."""
    s = model.sensor(sensor_id)
    if measure == "false_alarm":
        return 100.0 * sum(model.p(s.id, "none", r) for r in s.positive)
    detected = [t for t in s.detects if t in model.threats]
    miss = sum(sum(model.p(s.id, t, r) for r in s.negative) for t in detected)
    return 100.0 * miss / max(1, len(detected))
