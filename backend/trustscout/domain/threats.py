"""The threat variable of one building and the robot's prior over it."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from trustscout.domain.types import NONE_THREAT, DomainError, ThreatId


@dataclass(frozen=True)
class Threat:
    id: ThreatId
    label: str  # "armed gunmen", "dangerous chemicals"


@dataclass(frozen=True)
class ThreatSpace:
    """Threat types (``none`` first by convention) with the prior the robot starts each building from."""

    threats: tuple[Threat, ...]
    prior: Mapping[ThreatId, float]

    def __post_init__(self) -> None:
        ids = self.ids
        if NONE_THREAT not in ids:
            raise DomainError(f"threat types must include {NONE_THREAT!r}")
        if set(self.prior) != set(ids):
            raise DomainError(f"prior must give every threat type: {', '.join(ids)}")
        if any(p < 0 for p in self.prior.values()) or abs(sum(self.prior.values()) - 1) > 1e-9:
            raise DomainError("prior probabilities must be non-negative and sum to 1")

    @property
    def ids(self) -> tuple[ThreatId, ...]:
        return tuple(t.id for t in self.threats)

    @property
    def dangerous(self) -> tuple[ThreatId, ...]:
        return tuple(t for t in self.ids if t != NONE_THREAT)

    def label(self, threat: ThreatId) -> str:
        for t in self.threats:
            if t.id == threat:
                return t.label
        raise DomainError(f"unknown threat {threat!r}")
