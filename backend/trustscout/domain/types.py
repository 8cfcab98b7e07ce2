"""Names shared across the domain.

Readings are always strings: boolean sensors read ``"true"`` / ``"false"`` so that a
reading can be a JSON key, a template value and a database value without conversion.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Final, Literal

ThreatId = str
SensorId = str
Reading = str
Readings = Mapping[SensorId, Reading]
Belief = Mapping[ThreatId, float]

Action = Literal["gear", "no_gear"]
GEAR: Final[Action] = "gear"
NO_GEAR: Final[Action] = "no_gear"
ACTIONS: Final[tuple[Action, Action]] = (GEAR, NO_GEAR)

#: The threat id meaning "nothing dangerous inside".
NONE_THREAT: Final[ThreatId] = "none"


def other(action: Action) -> Action:
    """The recommendation not made."""
    return NO_GEAR if action == GEAR else GEAR


def combo_key(readings: Readings, order: tuple[SensorId, ...]) -> str:
    """Stable key of a reading combination, e.g. ``camera=false,microphone=nobody,nbc=true``."""
    return ",".join(f"{s}={readings[s]}" for s in order)


def parse_combo_key(key: str) -> dict[SensorId, Reading]:
    return dict(part.split("=", 1) for part in key.split(",") if part)


class DomainError(ValueError):
    """Bad input to the domain (an unknown sensor or reading, a missing reading)."""
