"""Config of the robot's world model: threats, prior, sensors, rewards, abilities, explanations."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BeforeValidator, Field, field_validator, model_validator

from trustscout.study.config.base import Frozen, Probability, ReadingStr, Slug, reading_text


def _reading_keys(value: object) -> object:
    if isinstance(value, dict):
        return {reading_text(k): v for k, v in value.items()}
    return value


Row = Annotated[dict[str, Probability], BeforeValidator(_reading_keys)]


class ThreatCfg(Frozen):
    id: Slug
    label: str = Field(description="How texts name this threat, e.g. 'armed gunmen'.")


class SensorCfg(Frozen):
    """A sensor and its default ``P(reading | threat)`` table.

    ``table`` rows are keyed by threat id; the row ``otherwise`` covers every threat not
    listed.  Boolean sensors read ``true``/``false``.
    """

    label: str
    readings: list[ReadingStr] = Field(min_length=2)
    default: ReadingStr
    detects: list[Slug] = Field(min_length=1)
    positive: list[ReadingStr] = Field(min_length=1)
    phrases: Annotated[dict[str, str], BeforeValidator(_reading_keys)] = Field(default_factory=dict)
    table: dict[str, Row]

    @model_validator(mode="after")
    def _consistent(self) -> SensorCfg:
        if len(set(self.readings)) != len(self.readings):
            raise ValueError("readings must be distinct")
        for name, values in (("default", [self.default]), ("positive", self.positive)):
            bad = [r for r in values if r not in self.readings]
            if bad:
                raise ValueError(f"{name} reading {bad[0]!r} is not one of {self.readings}")
        bad = [r for r in self.phrases if r not in self.readings]
        if bad:
            raise ValueError(f"phrase for unknown reading {bad[0]!r}")
        for threat, row in self.table.items():
            if set(row) != set(self.readings):
                raise ValueError(
                    f"table row {threat!r} must give every reading {self.readings}, got {sorted(row)}"
                )
            if any(p < 0 or p > 1 for p in row.values()) or abs(sum(row.values()) - 1) > 1e-9:
                raise ValueError(f"table row {threat!r} must be probabilities summing to 1")
        return self


#: sensor → threat (or ``otherwise``) → reading → probability; partial, overrides defaults.
TableOverride = dict[str, dict[str, Row]]


class RewardCfg(Frozen):
    """Reward numbers.  The policy threshold on P(threat) is ``gear cost / injury cost``."""

    gear_minutes: float = Field(ge=0, description="Minutes putting on protective gear costs.")
    injury_minutes: float = Field(ge=0, description="Minutes an injury costs.")
    injury_health: float = Field(ge=0, description="Health points an injury costs.")
    minute_weight: float = Field(ge=0, default=1.0)
    health_weight: float = Field(ge=0, default=1.0)
    completion: float = Field(default=1.0, description="Reward for each searched building.")
    compliance: Probability = Field(
        default=1.0, ge=0, le=1, description="The robot's P(teammate follows its advice)."
    )


class AbilityCfg(Frozen):
    """An ability level: which scripted sensor suite the world uses and how models differ.

    ``true_model`` changes the sensors the world samples from (a broken camera);
    ``believed_model`` changes what the robot thinks of its sensors (a bad model).
    """

    suite: str = "working"
    true_model: TableOverride = Field(default_factory=dict)
    believed_model: TableOverride = Field(default_factory=dict)
    description: str = ""


class ExplanationSetCfg(Frozen):
    shows: list[str] = Field(default_factory=list, description="Template ids shown proactively.")
    on_demand: list[str] = Field(
        default_factory=list, description="Template ids the participant may ask for."
    )
    description: str = ""

    @field_validator("shows", "on_demand")
    @classmethod
    def _distinct(cls, v: list[str]) -> list[str]:
        if len(set(v)) != len(v):
            raise ValueError("template ids must not repeat")
        return v


EmbodimentCfg = Literal["robot", "dog"]
