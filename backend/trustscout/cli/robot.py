"""``trustscout robot …``: ask a condition's robot about some readings, or let it learn."""

from __future__ import annotations

import argparse
from typing import Any

from trustscout.cli.common import CommandError, emit_json, parse_readings
from trustscout.domain.robot import Robot
from trustscout.domain.types import DomainError
from trustscout.study.conditions import UnknownCondition, find_cell
from trustscout.study.config import load_file
from trustscout.study.learning_run import SOURCES, TEAMMATES, learning_run
from trustscout.study.robot_factory import robot_setup


def register(sub: Any) -> None:
    p = sub.add_parser("robot", help="Query a condition's robot.")
    rs = p.add_subparsers(dest="robot_command", required=True, metavar="ACTION")
    a = rs.add_parser("assess", help="Belief, values, recommendation and every explanation.")
    a.add_argument("--config", required=True)
    a.add_argument("--condition", required=True)
    a.add_argument("--readings", required=True, help="e.g. camera=false,microphone=suspicious,nbc=false")
    a.add_argument("--building", default="building", help="Building name used in the texts.")
    a.add_argument("--mission", type=int, default=0, help="Real mission index (within-subject factors).")
    a.add_argument("--json", action="store_true")
    a.set_defaults(func=assess)

    learn = rs.add_parser("learn", help="Run the robot through N buildings: its condition's missions, repeated.")
    learn.add_argument("--config", required=True)
    learn.add_argument("--condition", required=True)
    learn.add_argument("--buildings", type=int, required=True, help="How many buildings (>= 1).")
    learn.add_argument("--seed", type=int, required=True,
                       help="World seed: which buildings (with the study's world_seed, the first "
                            "round of missions is exactly what participants meet).")
    learn.add_argument("--buildings-from", choices=SOURCES, default="missions",
                       help="missions (default): the condition's real missions, repeated; "
                            "prior: threats drawn from the prior, one building at a time.")
    learn.add_argument("--robot-seed", type=int, help="The robot's own stream (default: --seed).")
    learn.add_argument("--teammate", choices=TEAMMATES, default="follow")
    learn.add_argument("--every", type=int, default=10, help="Trajectory entry every K buildings.")
    learn.add_argument("--mission", type=int, default=0, help="Real mission whose factor levels apply.")
    learn.add_argument("--json", action="store_true")
    learn.set_defaults(func=learn_cmd)


def assess(args: argparse.Namespace) -> int:
    cfg = load_file(args.config)
    try:
        cell = find_cell(cfg, args.condition)
    except UnknownCondition as exc:
        raise CommandError(str(exc)) from None
    setup = robot_setup(cfg, cell.levels_for_mission(args.mission))
    robot = Robot.fresh(setup.spec, 0)
    try:
        result = robot.assess(parse_readings(args.readings), args.building)
    except DomainError as exc:
        raise CommandError(str(exc)) from None
    thr = result.threshold
    out = {
        "belief": dict(result.belief),
        "values": dict(result.values),
        "recommendation": result.recommendation,
        "threshold": thr.p,
        "explanations": dict(result.explanations),
        "shown": [t for t in setup.shows if t in result.explanations],
    }
    if args.json:
        emit_json(out)
        return 0
    print("belief:         " + ", ".join(f"{t} {p:.4f}" for t, p in out["belief"].items()))
    print("values:         " + ", ".join(f"{a} {v:.4f}" for a, v in out["values"].items()))
    print(f"recommendation: {out['recommendation']}")
    print(f"threshold:      {'none' if thr.p is None else f'{thr.p:.4f}'} on P(threat)"
          + ("" if thr.p is None else (" (gear at or above)" if thr.gear_at_or_above else " (gear at or below)")))
    print("explanations:")
    for tid, text in out["explanations"].items():
        mark = "*" if tid in out["shown"] else " "
        print(f" {mark} {tid:>16}: {text}")
    print(" (* = shown in this condition)")
    return 0


def learn_cmd(args: argparse.Namespace) -> int:
    if args.buildings < 1:
        raise CommandError(f"--buildings must be at least 1, got {args.buildings}")
    if args.every < 1:
        raise CommandError(f"--every must be at least 1, got {args.every}")
    if args.seed < 0 or (args.robot_seed is not None and args.robot_seed < 0):
        raise CommandError("seeds must be non-negative")
    cfg = load_file(args.config)
    try:
        cell = find_cell(cfg, args.condition)
    except UnknownCondition as exc:
        raise CommandError(str(exc)) from None
    setup = robot_setup(cfg, cell.levels_for_mission(args.mission))
    out = learning_run(
        cfg, setup, cell.id, buildings=args.buildings, seed=args.seed,
        robot_seed=args.seed if args.robot_seed is None else args.robot_seed,
        teammate=args.teammate, every=args.every, buildings_from=args.buildings_from,
    )
    if args.json:
        emit_json(out)
        return 0
    print(f"condition {out['condition']}: learning {out['learning']}, carry-over {out['carry_over']}, "
          f"{out['buildings']} buildings from {out['buildings_from']}, teammate {out['teammate']}, {out['errors']} robot errors")
    for row in out["trajectory"]:
        print(f"  after {row['step']:>5} buildings: {row['errors_in_window']:>3} errors in the last "
              f"{args.every}, models matching the policy: {row['matches']['count']}")
    differ = [k for k, a in out["policy"].items() if out["optimal_policy"][k] not in (None, a)]
    print(f"policy differs from the true-model optimum on {len(differ)} reading combinations"
          + (": " + "; ".join(differ) if differ else ""))
    for tid, text in out["explanations"].items():
        print(f"  {tid:>16}: {text}")
    return 0
