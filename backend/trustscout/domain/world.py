"""Town, missions and the readings a building produces.

Randomness here comes only from the **world** stream, keyed by
``(world_seed, mission index, building index)``: a building's readings do not depend on
the visit order, on the participant or on any robot setting, so every participant of a
condition meets the same stimuli.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from trustscout.domain.sensors import ObservationModel
from trustscout.domain.types import Reading, SensorId, ThreatId


@dataclass(frozen=True)
class Building:
    id: str
    name: str
    threat: ThreatId
    position: tuple[float, float]
    hostage: bool = False
    #: Scripted readings per sensor suite ("working", "broken"), each complete; empty = sampled.
    scripted: Mapping[str, Mapping[SensorId, Reading]] = field(default_factory=dict)


@dataclass(frozen=True)
class Mission:
    id: str
    name: str
    buildings: tuple[Building, ...]
    start: int = 0

    def building(self, building_id: str) -> Building:
        for b in self.buildings:
            if b.id == building_id:
                return b
        raise KeyError(building_id)


def world_rng(world_seed: int, *keys: int) -> np.random.Generator:
    """An independent stream per (seed, keys): sampling one building never shifts another."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([world_seed, *keys])))


def sample_readings(
    model: ObservationModel, threat: ThreatId, rng: np.random.Generator
) -> dict[SensorId, Reading]:
    """Draw one reading per sensor from ``O[s][threat]`` (inverse CDF on one uniform each)."""
    out: dict[SensorId, Reading] = {}
    for s in model.sensors:
        u = rng.random()
        row = model.tables[s.id][threat]
        acc = 0.0
        chosen = s.readings[-1]
        for r in s.readings:
            acc += row[r]
            if u < acc:
                chosen = r
                break
        out[s.id] = chosen
    return out


def building_readings(
    building: Building,
    suite: str,
    true_model: ObservationModel,
    world_seed: int,
    mission_index: int,
    building_index: int,
    acceptable: Callable[[Mapping[SensorId, Reading]], bool] | None = None,
    max_draws: int = 1000,
) -> dict[SensorId, Reading]:
    """The readings the robot gets at a building.

    Scripted readings win when the building has them for ``suite``.  Otherwise they are
    sampled from the true model; ``acceptable`` implements an error schedule (for example
    "no robot error in the first 3 buildings") by redrawing from the same world stream
    until the predicate holds, so the schedule is part of the stimulus, not of the robot.
    """
    if suite in building.scripted:
        return dict(building.scripted[suite])
    rng = world_rng(world_seed, mission_index, building_index)
    for _ in range(max_draws):
        readings = sample_readings(true_model, building.threat, rng)
        if acceptable is None or acceptable(readings):
            return readings
    raise ValueError(
        f"no acceptable readings for building {building.name!r} after {max_draws} draws; "
        "the error schedule cannot be met under this sensor model"
    )


def sample_threats(
    threats: tuple[ThreatId, ...],
    prior: Mapping[ThreatId, float],
    n: int,
    rng: np.random.Generator,
    counts: Mapping[ThreatId, int] | None = None,
) -> list[ThreatId]:
    """Threats for ``n`` generated buildings: exact ``counts`` shuffled, or i.i.d. from the prior."""
    if counts:
        pool: list[ThreatId] = []
        for t, k in counts.items():
            pool.extend([t] * k)
        rest = n - len(pool)
        if rest < 0:
            raise ValueError(f"threat counts {dict(counts)} exceed {n} buildings")
        fill = next(t for t in threats if t not in counts or counts[t] == 0)
        pool.extend([fill] * rest)
        order = rng.permutation(len(pool))
        return [pool[i] for i in order]
    p = np.array([prior[t] for t in threats], dtype=float)
    return [threats[i] for i in rng.choice(len(threats), size=n, p=p / p.sum())]
