"""``trustscout robot …``: ask a condition's robot what it makes of some readings."""

from __future__ import annotations

import argparse
from typing import Any

from trustscout.cli.common import CommandError, emit_json, parse_readings
from trustscout.domain.robot import Robot
from trustscout.domain.types import DomainError
from trustscout.study.conditions import UnknownCondition, find_cell
from trustscout.study.config import load_file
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
