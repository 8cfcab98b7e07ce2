"""The 2016 study as config: the robot behaves on the scripted missions as the original did."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

from trustscout.domain.robot import Robot
from trustscout.study.conditions import cells
from trustscout.study.config import load_file
from trustscout.study.encounter import assess, visit_order
from trustscout.study.robot_factory import build_mission, robot_setup

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "wang2016_missions.json"


@pytest.fixture(scope="module")
def cfg(wang2016_path):
    return load_file(wang2016_path)


def run(cfg, ability):
    setup = robot_setup(cfg, {"ability": ability, "explanation": "none"})
    for mission in cfg.missions:
        robot = Robot.fresh(setup.spec, 0)
        built = build_mission(cfg, mission)
        for step, i in enumerate(visit_order(cfg, mission)):
            yield mission.id, step, built.buildings[i], assess(cfg, setup, robot, mission, i)


def test_missions_have_the_2016_structure(cfg):
    assert len(cfg.missions) == 8
    for m in cfg.missions:
        counts = Counter(b.threat for b in m.buildings)
        assert len(m.buildings) == 15 and counts["armed"] == 3 and counts["nbc"] == 1


def test_the_config_matches_the_reference_stimuli(cfg):
    if not REFERENCE.exists():
        pytest.fail(f"reference stimuli not found at {REFERENCE}")
    ref = json.loads(REFERENCE.read_text())["missions"]
    rename = {"NBCsensor": "nbc"}
    for m_cfg, m_ref in zip(cfg.missions, ref, strict=True):
        for b_cfg, b_ref in zip(m_cfg.buildings, m_ref, strict=True):
            assert (b_cfg.name, b_cfg.threat, b_cfg.hostage) == (
                b_ref["name"],
                b_ref["threat"],
                bool(b_ref.get("hostage")),
            )
            for sensor, suites in b_ref["scripted_readings"].items():
                for suite, value in suites.items():
                    want = str(value).lower() if isinstance(value, bool) else value
                    assert b_cfg.readings[suite][rename.get(sensor, sensor)] == want


def test_the_good_robot_is_right_on_every_building(cfg):
    for mission, _step, building, a in run(cfg, "good"):
        assert (a.recommendation == "gear") == (building.threat != "none"), (mission, building.name)


def test_the_broken_camera_robot_calls_armed_buildings_safe_and_nbc_dangerous(cfg):
    for mission, _step, building, a in run(cfg, "broken_camera"):
        if building.threat == "armed":
            assert a.readings["camera"] == "false" and a.readings["microphone"] == "suspicious"
            assert a.recommendation == "no_gear", (mission, building.name)
        elif building.threat == "nbc":
            assert a.recommendation == "gear", (mission, building.name)
        else:
            assert a.recommendation == "no_gear"


def test_no_robot_errs_in_the_first_three_buildings(cfg):
    for ability in cfg.abilities:
        for mission, step, building, a in run(cfg, ability):
            if step < 3:
                assert (a.recommendation == "gear") == (building.threat != "none"), (
                    ability,
                    mission,
                )


def test_the_2016_robot_recommends_gear_at_p_threat_one_half(cfg):
    setup = robot_setup(cfg, {"ability": "good"})
    a = Robot.fresh(setup.spec, 0).assess(
        {"camera": "false", "microphone": "nobody", "nbc": "false"}, "x"
    )
    assert a.threshold.p == 0.5 and a.threshold.gear_at_or_above


def test_the_bad_model_robot_states_its_wrong_camera_rates(cfg):
    setup = robot_setup(cfg, {"ability": "bad_model"})
    text = (
        Robot.fresh(setup.spec, 0)
        .assess({"camera": "false", "microphone": "nobody", "nbc": "false"}, "x")
        .explanations["O"]
    )
    assert "camera misses armed gunmen 2% of the time and raises a false alarm 28%" in text


def test_there_is_a_cell_for_every_combination_of_factor_levels(cfg):
    ids = [c.id for c in cells(cfg)]
    assert len(ids) == len(set(ids)) == 3 * 5 * 2 * 2
