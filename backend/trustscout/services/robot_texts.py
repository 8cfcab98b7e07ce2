"""Every text a condition can show (for an ethics board) and the explanation explorer.

Both run the robot exactly as the participant flow does (``study.encounter``), with the
preview's teammate who follows the robot's advice, so the texts are the model's own.
"""

from __future__ import annotations

from typing import Any

from trustscout.domain.robot import Robot
from trustscout.study.conditions import cells, find_cell
from trustscout.study.config.schema import StudyConfig
from trustscout.study.encounter import assess, resolve, shown_report, visit_order
from trustscout.study.preview import PREVIEW_SEED, preview_cell
from trustscout.study.robot_factory import build_mission, robot_setup

FLOW_TEXTS = ("consent", "instructions", "debrief", "withdraw_offer")


def all_texts(cfg: StudyConfig) -> str:
    """Plain text: per condition, the flow texts and every building's report and after-texts."""
    out = [f"Study {cfg.slug}: {cfg.title}", "=" * 72, ""]
    for name in ("eligibility", "completion", "declined", "screened_out", "full", "failed_checks", "withdrawn", "expired"):
        out += [f"[{name}] {getattr(cfg.texts, name)}"]
    for survey in cfg.surveys:
        out += ["", f"Survey {survey.id}: {survey.title}", survey.instructions]
        out += [f"  - {item.id} ({item.type}): {item.prompt}" for item in survey.items]
    if cfg.quiz:
        out += ["", "Quiz"] + [f"  - {q.id}: {q.prompt}" for q in cfg.quiz.questions]
    for cell in cells(cfg):
        factors = {**cell.factors(), "condition": cell.id}
        out += ["", "=" * 72, f"Condition {cell.id}: " + ", ".join(f"{k}={v}" for k, v in cell.factors().items()), ""]
        for name in FLOW_TEXTS:
            out += [f"[{name}]", cfg.texts.for_cell(name, factors), ""]
        result = preview_cell(cfg, cell)
        for m in result["missions"]:
            out += [f"-- mission {m['name']}{' (practice)' if m['practice'] else ''}"]
            for b in m["buildings"]:
                out.append(f"  {b['step']:>2}. {b['building']}: {b['text']}")
                for extra in ("after", "learned"):
                    if b.get(extra):
                        out.append(f"      ({extra}) {b[extra]}")
        setup = robot_setup(cfg, cell.levels_for_mission(0))
        if setup.on_demand:
            out += ["", "On-demand questions: " + "; ".join(f"{t} = {cfg.texts.question_label(t)!r}" for t in setup.on_demand)]
    return "\n".join(out) + "\n"


def explore(cfg: StudyConfig, condition: str, mission_index: int, readings: dict[str, str],
            after_buildings: int = 0, building: int = 0) -> dict[str, Any]:
    """What the robot of ``condition`` says to ``readings`` in real mission ``mission_index``
    (0-based), after learning from the first ``after_buildings`` buildings of that mission's
    preview run (carried over from earlier missions when the study carries the robot over)."""
    cell = find_cell(cfg, condition)
    robot: Robot | None = None
    for r_i in range(mission_index + 1):
        mission = cfg.missions[r_i]
        setup = robot_setup(cfg, cell.levels_for_mission(r_i))
        if robot is None or cfg.carry_over == "fresh":
            robot = Robot.fresh(setup.spec, PREVIEW_SEED)
        else:
            robot = Robot.restore(setup.spec, robot.state())
        order = visit_order(cfg, mission)
        steps = order if r_i < mission_index else order[:after_buildings]
        if r_i < mission_index and cfg.carry_over == "fresh":
            continue
        for index in steps:
            a = assess(cfg, setup, robot, mission, index)
            resolve(cfg, robot, mission, index, a, a.recommendation)
    assert robot is not None
    setup = robot_setup(cfg, cell.levels_for_mission(mission_index))
    built = build_mission(cfg, cfg.missions[mission_index])
    name = built.buildings[min(max(building, 0), len(built.buildings) - 1)].name
    a = robot.assess(readings, name, "planned")
    shown = shown_report(setup, a)
    return {
        "building": name,
        "condition": cell.id, "levels": cell.levels_for_mission(mission_index),
        "readings": dict(a.readings), "belief": dict(a.belief), "values": dict(a.values),
        "recommendation": a.recommendation, "shown": list(zip(shown.ids, shown.texts, strict=True)),
        "on_demand": [(t, cfg.texts.question_label(t), a.explanations.get(t, "")) for t in setup.on_demand],
        "all": sorted(a.explanations.items()), "digest": robot.digest(),
    }
