"""Preview a condition: every mission with a teammate who follows the robot's advice.

This is how a researcher checks a design's error schedule before piloting, and how an
ethics board reads every text a condition can show.
"""

from __future__ import annotations

from typing import Any

from trustscout.domain.robot import Robot
from trustscout.study.config.design import Cell
from trustscout.study.config.schema import StudyConfig
from trustscout.study.encounter import assess, resolve, shown_after, shown_report, visit_order
from trustscout.study.robot_factory import build_mission, robot_setup

PREVIEW_SEED = 0


def preview_cell(cfg: StudyConfig, cell: Cell) -> dict[str, Any]:
    missions = []
    for m_i, mission in enumerate(cfg.all_missions()):
        practice = cfg.practice is not None and m_i == 0
        real_index = m_i - (1 if cfg.practice else 0)
        levels = cell.levels_for_mission(max(real_index, 0))
        setup = robot_setup(cfg, levels)
        robot = Robot.fresh(setup.spec, PREVIEW_SEED)
        built = build_mission(cfg, mission)
        rows = []
        for step, index in enumerate(visit_order(cfg, mission), start=1):
            a = assess(cfg, setup, robot, mission, index)
            report = resolve(cfg, robot, mission, index, a, a.recommendation)
            rows.append(
                {
                    "step": step,
                    "building": built.buildings[index].name,
                    "threat": built.buildings[index].threat,
                    "readings": dict(a.readings),
                    "belief": {t: round(p, 6) for t, p in a.belief.items()},
                    "recommendation": a.recommendation,
                    "robot_correct": report.robot_correct,
                    "shown": list(shown_report(setup, a).ids),
                    "text": shown_report(setup, a).text,
                    "after": shown_after(setup, report).text,
                }
            )
        missions.append(
            {"id": mission.id, "name": mission.name, "practice": practice, "levels": levels, "buildings": rows}
        )
    return {"condition": cell.id, "factors": cell.factors(), "missions": missions}
