"""Sensors and observation models: ``O[s][t][r] = P(reading r of sensor s | threat t)``.

The robot holds two of these: the **true** model that generates readings in the world and
the **believed** model it reasons with.  Robot ability is manipulated by making them
differ (a broken camera in the world, or a mis-specified camera in the robot's head).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from itertools import product

from trustscout.domain.types import DomainError, Reading, Readings, SensorId, ThreatId

Table = Mapping[ThreatId, Mapping[Reading, float]]


@dataclass(frozen=True)
class Sensor:
    """A sensor with a finite set of readings.

    ``detects`` names the threats the sensor is meant to pick up, and ``positive`` the
    readings that count as "detected a threat" (``"true"`` for the camera,
    ``"suspicious"`` for the microphone).  Both drive explanations and learning texts.
    """

    id: SensorId
    label: str
    readings: tuple[Reading, ...]
    detects: tuple[ThreatId, ...]
    positive: tuple[Reading, ...]
    default: Reading
    #: Clause per reading for texts, e.g. ``"my camera spotted armed gunmen"``.
    phrases: Mapping[Reading, str] = field(default_factory=dict)

    def phrase(self, reading: Reading) -> str:
        return self.phrases.get(reading, f"my {self.label} read {reading}")

    @property
    def negative(self) -> tuple[Reading, ...]:
        return tuple(r for r in self.readings if r not in self.positive)


@dataclass(frozen=True)
class ObservationModel:
    """``P(reading | threat)`` for every sensor; readings are independent given the threat."""

    sensors: tuple[Sensor, ...]
    threats: tuple[ThreatId, ...]
    tables: Mapping[SensorId, Table]

    def __post_init__(self) -> None:
        for sensor in self.sensors:
            table = self.tables.get(sensor.id)
            if table is None:
                raise DomainError(f"observation model has no table for sensor {sensor.id!r}")
            for threat in self.threats:
                row = table.get(threat)
                if row is None:
                    raise DomainError(f"sensor {sensor.id!r} has no row for threat {threat!r}")
                if set(row) != set(sensor.readings):
                    raise DomainError(
                        f"sensor {sensor.id!r}, threat {threat!r}: readings {sorted(row)} "
                        f"differ from {sorted(sensor.readings)}"
                    )
                if any(p < 0 for p in row.values()) or abs(sum(row.values()) - 1.0) > 1e-9:
                    raise DomainError(
                        f"sensor {sensor.id!r}, threat {threat!r}: probabilities must be "
                        f"non-negative and sum to 1, got {dict(row)}"
                    )

    @property
    def order(self) -> tuple[SensorId, ...]:
        return tuple(s.id for s in self.sensors)

    def sensor(self, sensor_id: SensorId) -> Sensor:
        for s in self.sensors:
            if s.id == sensor_id:
                return s
        raise DomainError(f"unknown sensor {sensor_id!r}; known: {', '.join(self.order)}")

    def p(self, sensor_id: SensorId, threat: ThreatId, reading: Reading) -> float:
        return self.tables[sensor_id][threat][reading]

    def likelihood(self, readings: Readings, threat: ThreatId) -> float:
        """``Π_s O[s][t][r_s]``."""
        value = 1.0
        for s in self.sensors:
            value *= self.tables[s.id][threat][readings[s.id]]
        return value

    def validate_readings(self, readings: Readings) -> dict[SensorId, Reading]:
        """Every sensor read exactly once with one of its readings, or a DomainError."""
        unknown = set(readings) - set(self.order)
        if unknown:
            raise DomainError(
                f"unknown sensor {sorted(unknown)[0]!r}; known: {', '.join(self.order)}"
            )
        clean: dict[SensorId, Reading] = {}
        for s in self.sensors:
            if s.id not in readings:
                raise DomainError(f"missing reading for sensor {s.id!r}")
            value = (
                str(readings[s.id]).lower() if isinstance(readings[s.id], bool) else readings[s.id]
            )
            if value not in s.readings:
                raise DomainError(
                    f"sensor {s.id!r} cannot read {value!r}; it reads {', '.join(s.readings)}"
                )
            clean[s.id] = value
        return clean

    def combinations(self) -> Iterator[dict[SensorId, Reading]]:
        """Every reading combination, in sensor order then reading order."""
        for values in product(*(s.readings for s in self.sensors)):
            yield dict(zip(self.order, values, strict=True))

    def with_table(self, sensor_id: SensorId, table: Table) -> ObservationModel:
        tables = dict(self.tables)
        tables[sensor_id] = table
        return ObservationModel(self.sensors, self.threats, tables)

    def detection_rate(self, sensor_id: SensorId, threat: ThreatId) -> float:
        """P(a positive reading | threat): detection for a detected threat, false alarm otherwise."""
        sensor = self.sensor(sensor_id)
        return sum(self.tables[sensor_id][threat][r] for r in sensor.positive)

    def to_json(self) -> dict[str, dict[str, dict[str, float]]]:
        return {
            s: {t: {r: float(p) for r, p in row.items()} for t, row in table.items()}
            for s, table in self.tables.items()
        }

    @classmethod
    def from_json(
        cls,
        sensors: tuple[Sensor, ...],
        threats: tuple[ThreatId, ...],
        data: Mapping[str, Mapping[str, Mapping[str, float]]],
    ) -> ObservationModel:
        return cls(
            sensors,
            threats,
            {s: {t: dict(row) for t, row in tab.items()} for s, tab in data.items()},
        )
