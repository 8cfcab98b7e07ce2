from __future__ import annotations

import json

import pytest
from tests.support.models import spec

from trustscout.domain.canonical import canonical_json
from trustscout.domain.robot import Robot, robot_correct
from trustscout.domain.types import DomainError

READ = {"camera": "false", "microphone": "suspicious", "nbc": "false"}


def test_state_round_trips_exactly_and_its_digest_identifies_it():
    robot = Robot.fresh(spec(), 42)
    robot.rng.random()  # advance the robot's own stream
    state = json.loads(canonical_json(robot.state()))
    again = Robot.restore(spec(), state)
    assert canonical_json(again.state()) == canonical_json(robot.state())
    assert again.digest() == robot.digest()
    assert again.rng.random() == robot.rng.random()
    assert Robot.fresh(spec(), 43).digest() != Robot.fresh(spec(), 42).digest()


def test_assessment_records_the_digest_of_the_state_it_decided_in():
    robot = Robot.fresh(spec(), 1)
    before = robot.digest()
    a = robot.assess(READ, "Library")
    assert a.state_digest == before


@pytest.mark.parametrize(
    "readings, message",
    [
        ({"camera": "false", "microphone": "suspicious"}, "missing reading for sensor 'nbc'"),
        ({**READ, "radar": "on"}, "unknown sensor 'radar'"),
        ({**READ, "microphone": "shouting"}, "cannot read 'shouting'"),
    ],
)
def test_bad_readings_are_refused_with_a_clear_message(readings, message):
    with pytest.raises(DomainError, match=message):
        Robot.fresh(spec(), 0).assess(readings, "Library")


def test_robot_correct_means_gear_exactly_when_a_threat_was_present():
    assert robot_correct("gear", "armed") and robot_correct("no_gear", "none")
    assert not robot_correct("no_gear", "nbc") and not robot_correct("gear", "none")


def test_outcome_reports_injury_time_and_correctness():
    robot = Robot.fresh(spec(), 0)
    a = robot.assess(READ, "Library")  # 2016 robot: P(threat) ≈ 0.37 → no gear
    report = robot.report_outcome(a, "armed", "no_gear")
    assert report.followed and not report.robot_correct and not report.participant_correct
    assert (
        report.outcome.injured and report.outcome.minutes == 4 and report.outcome.health_lost == 2
    )
    assert "Library" in report.texts["acknowledgement"]
