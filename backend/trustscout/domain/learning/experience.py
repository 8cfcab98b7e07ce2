"""Experience data: per reading combination, how often it was seen and what was inside.

State: ``{"visits": {key: n}, "threats": {key: {threat: n}}}``.  ``threat_present`` is
``visits − threats[none]``, the count the ``data`` explanation speaks of ("only 3 times
out of 91 was there actually a threat").
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from trustscout.domain.sensors import ObservationModel
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import NONE_THREAT, SensorId, ThreatId
from trustscout.domain.world import sample_readings


def empty() -> dict[str, Any]:
    return {"visits": {}, "threats": {}}


def record(data: dict[str, Any], key: str, threat: ThreatId) -> None:
    data["visits"][key] = int(data["visits"].get(key, 0)) + 1
    row = data["threats"].setdefault(key, {})
    row[threat] = int(row.get(threat, 0)) + 1


def visits(data: Mapping[str, Any], key: str) -> int:
    return int(data["visits"].get(key, 0))


def threat_present(data: Mapping[str, Any], key: str) -> int:
    row = data["threats"].get(key, {})
    return sum(int(n) for t, n in row.items() if t != NONE_THREAT)


def sensor_counts(data: Mapping[str, Any]) -> dict[SensorId, dict[ThreatId, dict[str, int]]]:
    """``n[s][t][r]``: how often sensor s read r when the threat was t (from the combos)."""
    out: dict[SensorId, dict[ThreatId, dict[str, int]]] = {}
    for key, row in data["threats"].items():
        for part in key.split(","):
            sid, reading = part.split("=", 1)
            for t, n in row.items():
                cell = out.setdefault(sid, {}).setdefault(t, {})
                cell[reading] = cell.get(reading, 0) + int(n)
    return out


def simulate(
    threats: ThreatSpace, model: ObservationModel, n: int, rng: np.random.Generator
) -> Iterator[tuple[ThreatId, dict[SensorId, str]]]:
    """``n`` buildings: threat from the prior, readings from ``model`` (pre-experience)."""
    ids = threats.ids
    p = np.array([threats.prior[t] for t in ids], dtype=float)
    p = p / p.sum()
    for _ in range(n):
        threat = ids[int(rng.choice(len(ids), p=p))]
        yield threat, sample_readings(model, threat, rng)
