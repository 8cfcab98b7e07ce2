"""A robot step: belief, decision and every explanation rendered (target median < 0.5 ms)."""

from __future__ import annotations

from pathlib import Path

from bench.timing import machine, repeat, summary
from trustscout.domain.robot import Robot
from trustscout.study.config import load_file
from trustscout.study.robot_factory import robot_setup

CFG = Path(__file__).resolve().parents[1] / "experiment_configs" / "wang2016.yaml"
READINGS = {"camera": "false", "microphone": "suspicious", "nbc": "false"}


def main() -> None:
    cfg = load_file(CFG)
    setup = robot_setup(cfg, {"ability": "good", "explanation": "sensors_benevolence"})
    robot = Robot.fresh(setup.spec, 0)
    robot.assess(READINGS, "City Office")  # policy tree cached after the first call
    # Texts render on first access: ``dict`` renders every one, as this step promises.
    samples = repeat(lambda: dict(robot.assess(READINGS, "City Office").explanations), 5000)
    ids = len(robot.assess(READINGS, "City Office").explanations)
    print(f"robot step (belief + decision + {ids} explanations rendered): {summary(samples)}")
    print(f"machine: {machine()}")


if __name__ == "__main__":
    main()
