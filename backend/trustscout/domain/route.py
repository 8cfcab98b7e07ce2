"""Which building the robot visits next.

Scripted (the default): the listed order, beginning at the marked start.  Lookahead:
the next building on the shortest path through the next ``horizon`` unvisited buildings
(travel time = Euclidean distance / speed); ties go to the earlier-listed building, so
the route is deterministic.  Directed: the participant's choice among unvisited ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import permutations

from trustscout.domain.world import Mission


@dataclass(frozen=True)
class Leg:
    index: int
    minutes: float
    reason: str  # "planned", "nearest", "directed"


def scripted_order(mission: Mission) -> list[int]:
    n = len(mission.buildings)
    return [mission.start] + [i for i in range(n) if i != mission.start]


def travel_minutes(a: tuple[float, float], b: tuple[float, float], speed: float) -> float:
    return math.dist(a, b) / speed


def lookahead_next(
    mission: Mission, current: int, visited: Sequence[int], horizon: int, speed: float
) -> Leg:
    unvisited = [i for i in range(len(mission.buildings)) if i not in visited and i != current]
    if not unvisited:
        raise ValueError("every building has been visited")
    pos = [b.position for b in mission.buildings]
    depth = max(1, min(horizon, len(unvisited)))
    best: tuple[float, int] | None = None
    for path in permutations(unvisited, depth):
        total, here = 0.0, current
        for i in path:
            total += travel_minutes(pos[here], pos[i], speed)
            here = i
        key = (round(total, 9), path[0])
        if best is None or key < best:
            best = key
    assert best is not None
    first = best[1]
    return Leg(first, travel_minutes(pos[current], pos[first], speed), "nearest")


def directed_next(
    mission: Mission, current: int, visited: Sequence[int], choice: int, speed: float
) -> Leg:
    if choice in visited or choice == current or not 0 <= choice < len(mission.buildings):
        raise ValueError(f"building {choice} is not an unvisited building of this mission")
    pos = mission.buildings
    return Leg(
        choice, travel_minutes(pos[current].position, pos[choice].position, speed), "directed"
    )
