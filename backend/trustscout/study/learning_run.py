"""A learning run: a condition's robot through N buildings drawn from its true world.

Building i's threat (from the prior) and readings (from the condition's **true** sensor
model) come from the world stream keyed by ``(seed, 20000, i)``; a random teammate's
choice from ``(seed, 30000, i)``.  The robot draws only on its own stream (``robot_seed``),
so changing the robot seed never changes the buildings.  With ``carry_over: fresh`` the
robot is replaced by a fresh one every mission length (the first real mission's number of
buildings), as in the 2016 study; with ``across_missions`` one robot learns throughout.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from trustscout.domain.belief import posterior
from trustscout.domain.canonical import digest
from trustscout.domain.decision import decide
from trustscout.domain.robot import Robot
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import GEAR, NO_GEAR, Action, ThreatId, combo_key
from trustscout.domain.world import sample_readings, world_rng
from trustscout.study.config.schema import StudyConfig
from trustscout.study.robot_factory import RobotSetup, build_mission

TEAMMATES = ("follow", "ignore", "random")


@dataclass(frozen=True)
class DrawnBuilding:
    index: int
    threat: ThreatId
    readings: dict[str, str]


def draw_buildings(threats: ThreatSpace, true_model: ObservationModel, n: int, seed: int) -> Iterator[DrawnBuilding]:
    ids = threats.ids
    p = np.array([threats.prior[t] for t in ids], dtype=float)
    p = p / p.sum()
    for i in range(n):
        rng = world_rng(seed, 20_000, i)
        threat = ids[int(rng.choice(len(ids), p=p))]
        yield DrawnBuilding(i, threat, sample_readings(true_model, threat, rng))


def teammate_action(kind: str, recommendation: Action, seed: int, index: int) -> Action:
    if kind == "follow":
        return recommendation
    if kind == "ignore":
        return NO_GEAR if recommendation == GEAR else GEAR
    return GEAR if world_rng(seed, 30_000, index).random() < 0.5 else NO_GEAR


def model_json(model: ObservationModel) -> dict[str, dict[str, dict[str, float]]]:
    return {s.id: {t: dict(model.tables[s.id][t]) for t in model.threats} for s in model.sensors}


def optimal_policy(setup: RobotSetup) -> dict[str, Action | None]:
    """The policy the robot would follow if it knew the true sensor model."""
    spec, model = setup.spec, setup.true_model
    out: dict[str, Action | None] = {}
    for combo in model.combinations():
        post = posterior(spec.threats.prior, model, combo)
        out[combo_key(combo, model.order)] = None if post.impossible else decide(spec.reward, post.belief).recommendation
    return out


def q_table(robot: Robot) -> dict[str, dict[str, float]]:
    """Model-free: the learned Q; otherwise ``α_a·b(ω)`` of the robot's current model."""
    if robot.spec.mode == "model_free":
        return {k: dict(v) for k, v in robot.learning["q"].items()}
    out = {}
    for combo in robot.model.combinations():
        post = posterior(robot.spec.threats.prior, robot.model, combo)
        out[combo_key(combo, robot.model.order)] = dict(decide(robot.reward, post.belief).values)
    return out


def matches_json(robot: Robot) -> dict[str, Any]:
    m = robot.matched().matches
    names = [p.name for p in m.table.problem.parameters]
    return {
        "count": m.count,
        "total": m.total,
        "exact": m.exact,
        "disagreements": m.disagreements,
        "rule": m.rule,
        "chosen": {n: float(v) for n, v in zip(names, m.chosen, strict=True)},
        "agreement": {n: float(v) for n, v in m.agreement().items()},
        "ranges": {n: [float(lo), float(hi)] for n, (lo, hi) in zip(names, m.ranges, strict=True)},
    }


def snapshot(robot: Robot) -> dict[str, Any]:
    believed = robot.matched().model if robot.spec.mode == "model_free" else robot.model
    policy = robot.policy()[0]
    return {
        "believed_model": model_json(believed),
        "q": q_table(robot),
        "policy": dict(policy),
        "visits": dict(robot.learning.get("experience", {}).get("visits", {})),
        "matches": matches_json(robot),
    }


def learning_run(
    cfg: StudyConfig,
    setup: RobotSetup,
    condition: str,
    *,
    buildings: int,
    seed: int,
    robot_seed: int,
    teammate: str = "follow",
    every: int = 10,
) -> dict[str, Any]:
    mission_length = len(build_mission(cfg, cfg.missions[0]).buildings)
    robot = Robot.fresh(setup.spec, robot_seed)
    trajectory = []
    errors = window_errors = resets = 0
    explanations: dict[str, str] = {}
    drawn = list(draw_buildings(setup.spec.threats, setup.true_model, buildings, seed))
    for b in drawn:
        if cfg.carry_over == "fresh" and b.index > 0 and b.index % mission_length == 0:
            robot = Robot.fresh(setup.spec, robot_seed)
            resets += 1
        a = robot.assess(b.readings, f"building {b.index + 1}")
        report = robot.report_outcome(a, b.threat, teammate_action(teammate, a.recommendation, seed, b.index))
        if not report.robot_correct:
            errors += 1
            window_errors += 1
        explanations = {**a.explanations, **report.texts}
        if (b.index + 1) % every == 0 or b.index + 1 == buildings:
            trajectory.append({"step": b.index + 1, "errors": errors, "errors_in_window": window_errors,
                               **snapshot(robot)})
            window_errors = 0
    final = snapshot(robot)
    return {
        "condition": condition,
        "learning": setup.spec.mode,
        "carry_over": cfg.carry_over,
        "mission_length": mission_length,
        "resets": resets,
        "buildings": buildings,
        "seed": seed,
        "robot_seed": robot_seed,
        "teammate": teammate,
        "errors": errors,
        #: Identifies the buildings drawn (threats and readings): depends on --seed only.
        "world_digest": digest([[b.threat, b.readings] for b in drawn]),
        "believed_model": final["believed_model"],
        "true_model": model_json(setup.true_model),
        "q": final["q"],
        "policy": final["policy"],
        "optimal_policy": optimal_policy(setup),
        "visits": final["visits"],
        "matches": final["matches"],
        "explanations": explanations,
        "trajectory": trajectory,
    }
