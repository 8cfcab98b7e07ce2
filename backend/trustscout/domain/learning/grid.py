"""The grid of candidate observation models that policy matching searches.

A grid parameter is one sensor rate: ``detect`` = P(positive reading | a threat the sensor
detects), or ``false_alarm`` = P(positive reading | any other threat).  Setting a rate to
``v`` rescales the row: positive readings share ``v`` and negative readings share ``1 − v``
in the proportions of the robot's initial model (equally where that model gives the side
no mass), so a 3-valued microphone keeps its nobody : friendly split.  Rows no parameter
governs keep the initial model's values.  Candidates are every combination of parameter
values (the Cartesian product), ``Π_p |values_p|`` of them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

from trustscout.domain.learning.exact import exact_delta, fraction
from trustscout.domain.reward import RewardModel
from trustscout.domain.sensors import ObservationModel, Sensor
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import DomainError, Reading, SensorId, ThreatId

RATES = ("detect", "false_alarm")
TENTHS: tuple[Fraction, ...] = tuple(Fraction(k, 10) for k in range(11))


@dataclass(frozen=True)
class GridParameter:
    sensor: SensorId
    rate: str  # "detect" | "false_alarm"
    values: tuple[Fraction, ...] = TENTHS

    @property
    def name(self) -> str:
        return f"{self.sensor}.{self.rate}"


@dataclass(frozen=True)
class SensorShape:
    """What matching needs of a sensor: hashable, unlike ``Sensor`` (which holds phrases)."""

    id: SensorId
    readings: tuple[Reading, ...]
    detects: tuple[ThreatId, ...]
    positive: tuple[Reading, ...]

    @classmethod
    def of(cls, s: Sensor) -> SensorShape:
        return cls(s.id, s.readings, s.detects, s.positive)


Rows = tuple[tuple[SensorId, tuple[tuple[ThreatId, tuple[tuple[Reading, Fraction], ...]], ...]], ...]


@dataclass(frozen=True)
class MatchingProblem:
    """Everything the code table depends on; hashable, so tables are cached per problem."""

    sensors: tuple[SensorShape, ...]
    threats: tuple[ThreatId, ...]
    prior: tuple[tuple[ThreatId, Fraction], ...]
    delta: tuple[tuple[ThreatId, Fraction], ...]
    base: Rows
    parameters: tuple[GridParameter, ...]

    def base_row(self, sensor: SensorId, threat: ThreatId) -> dict[Reading, Fraction]:
        for sid, rows in self.base:
            if sid == sensor:
                return dict(dict(rows)[threat])
        raise KeyError(sensor)

    def governing(self, sensor: SensorShape, threat: ThreatId) -> int | None:
        """Index of the parameter that sets this sensor's row for this threat, if any."""
        rate = "detect" if threat in sensor.detects else "false_alarm"
        for i, p in enumerate(self.parameters):
            if p.sensor == sensor.id and p.rate == rate:
                return i
        return None

    @property
    def size(self) -> int:
        n = 1
        for p in self.parameters:
            n *= len(p.values)
        return n

    def row(self, sensor: SensorShape, threat: ThreatId, value: Fraction | None) -> dict[Reading, Fraction]:
        """The sensor's row for ``threat`` with its governing rate set to ``value``."""
        base = self.base_row(sensor.id, threat)
        if value is None:
            return base
        out: dict[Reading, Fraction] = {}
        for side, mass in ((sensor.positive, value), (tuple(r for r in sensor.readings if r not in sensor.positive), 1 - value)):
            total = sum((base[r] for r in side), Fraction(0))
            for r in side:
                out[r] = mass * (base[r] / total if total else Fraction(1, len(side)))
        return out

    def prior_values(self) -> tuple[Fraction, ...]:
        """Each parameter's value in the initial model (the mean over the rows it governs)."""
        out = []
        for p in self.parameters:
            s = next(x for x in self.sensors if x.id == p.sensor)
            rows = [t for t in self.threats if (t in s.detects) == (p.rate == "detect")]
            rates = [sum((self.base_row(s.id, t)[r] for r in s.positive), Fraction(0)) for t in rows]
            out.append(sum(rates, Fraction(0)) / len(rates) if rates else Fraction(0))
        return tuple(out)

    def model(self, values: Sequence[Fraction], sensors: Sequence[Sensor]) -> ObservationModel:
        """The candidate with these parameter values, as the robot's float model."""
        tables: dict[str, dict[str, dict[str, float]]] = {}
        for s in self.sensors:
            tables[s.id] = {}
            for t in self.threats:
                g = self.governing(s, t)
                row = self.row(s, t, None if g is None else values[g])
                tables[s.id][t] = {r: float(p) for r, p in row.items()}
        return ObservationModel(tuple(sensors), self.threats, tables)


def problem_for(
    model: ObservationModel,
    threats: ThreatSpace,
    reward: RewardModel,
    parameters: Sequence[GridParameter],
) -> MatchingProblem:
    """The matching problem around the robot's initial model, prior and rewards."""
    shapes = tuple(SensorShape.of(s) for s in model.sensors)
    names = [p.name for p in parameters]
    if len(set(names)) != len(names):
        raise DomainError("a grid parameter is listed twice")
    for p in parameters:
        if p.sensor not in model.order:
            raise DomainError(f"grid parameter {p.name!r}: unknown sensor")
        if p.rate not in RATES:
            raise DomainError(f"grid parameter {p.name!r}: rate must be one of {RATES}")
        if not p.values or any(v < 0 or v > 1 for v in p.values) or len(set(p.values)) != len(p.values):
            raise DomainError(f"grid parameter {p.name!r}: values must be distinct rates in [0, 1]")
    base: Rows = tuple(
        (s.id, tuple((t, tuple((r, fraction(model.tables[s.id][t][r])) for r in s.readings)) for t in model.threats))
        for s in model.sensors
    )
    prior = {t: fraction(threats.prior[t]) for t in model.threats}
    delta = exact_delta(reward, model.threats)
    return MatchingProblem(
        shapes,
        tuple(model.threats),
        tuple(prior.items()),
        tuple(delta.items()),
        base,
        tuple(parameters),
    )


def default_parameters(sensors: Sequence[Sensor]) -> tuple[GridParameter, ...]:
    """Every sensor's detection and false-alarm rate on 0, 0.1, …, 1."""
    return tuple(GridParameter(s.id, rate) for s in sensors for rate in RATES)


def as_mapping(pairs: tuple[tuple[ThreatId, Fraction], ...]) -> Mapping[ThreatId, Fraction]:
    return dict(pairs)
