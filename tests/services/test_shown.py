"""Reusing the shown assessment on resolve records exactly what assessing again records."""

from __future__ import annotations

from pathlib import Path

from trustscout.domain.robot import Robot
from trustscout.services import shown
from trustscout.study.conditions import cells
from trustscout.study.config.loader import parse_text
from trustscout.study.encounter import assess, resolve
from trustscout.study.robot_factory import build_mission
from trustscout.study.runs import setup_for

RL = Path(__file__).resolve().parents[2] / "experiment_configs" / "rl_transparency.yaml"


def _exploring_setup():
    # ε-greedy exploration draws from the robot's stream while assessing: the one side
    # effect the memo has to reproduce.
    text = RL.read_text(encoding="utf-8").replace("exploration: 0.0", "exploration: 0.5")
    cfg = parse_text(text, str(RL))
    for cell in cells(cfg):
        setup = setup_for(cfg, cell.levels_for_mission(0))
        if setup.spec.learning_spec.model_free.exploration > 0 and setup.spec.mode == "model_free":
            return cfg, setup
    raise AssertionError("rl_transparency.yaml has no model-free condition")


def test_a_kept_assessment_resolves_to_the_same_outcome_and_digests_as_assessing_again():
    cfg, setup = _exploring_setup()
    mission = cfg.all_missions()[0]
    shown.clear()
    before = Robot.fresh(setup.spec, 7).state()
    for index in range(len(build_mission(cfg, mission).buildings)):
        shower = Robot.restore(setup.spec, before)
        a = assess(cfg, setup, shower, mission, index, "planned")
        shown.keep(setup, shower, a, mission.id, index, "planned")

        reused = Robot.restore(setup.spec, before)
        kept = shown.take(setup, reused, a.state_digest, mission.id, index, "planned")
        again = Robot.restore(setup.spec, before)
        fresh = assess(cfg, setup, again, mission, index, "planned")

        assert kept == fresh
        assert reused.digest() == again.digest()
        r1 = resolve(cfg, reused, mission, index, kept, "gear")
        r2 = resolve(cfg, again, mission, index, fresh, "gear")
        assert r1 == r2
        assert reused.digest() == again.digest()
        before = again.state()
    # the test really exercised the stream: assessing moved it
    probe = Robot.restore(setup.spec, before)
    start = probe.digest()
    assess(cfg, setup, probe, mission, 0, "planned")
    assert probe.digest() != start


def test_an_assessment_is_used_once_and_only_for_its_own_robot_state():
    cfg, setup = _exploring_setup()
    mission = cfg.all_missions()[0]
    shown.clear()
    robot = Robot.fresh(setup.spec, 3)
    state = robot.state()
    a = assess(cfg, setup, robot, mission, 0, "planned")
    shown.keep(setup, robot, a, mission.id, 0, "planned")
    other = Robot.restore(setup.spec, state)
    assert shown.take(setup, other, "not-this-state", mission.id, 0, "planned") is None
    assert shown.take(setup, other, a.state_digest, mission.id, 1, "planned") is None
    assert shown.take(setup, other, a.state_digest, mission.id, 0, "planned") is not None
    assert shown.take(setup, other, a.state_digest, mission.id, 0, "planned") is None
