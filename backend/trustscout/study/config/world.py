"""Config of the town and the missions: scripted buildings or buildings generated from priors."""

from __future__ import annotations

import re

from pydantic import Field, model_validator

from trustscout.study.config.base import Frozen, ReadingStr, Slug


def slugify(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_") or "building"


class PlaceCfg(Frozen):
    """A named place on the map; positions are in the 1000 × 600 map coordinate space."""

    name: str
    position: tuple[float, float]
    area: Slug | None = Field(
        default=None, description="The part of the town the place is in (a generated mission may keep to one)."
    )


class TownCfg(Frozen):
    name: str
    places: list[PlaceCfg] = Field(min_length=1)


class BuildingCfg(Frozen):
    name: str
    threat: Slug
    position: tuple[float, float] | None = None
    hostage: bool = False
    #: suite ("working" / "broken") → sensor → reading; a sensor not given reads its default.
    readings: dict[str, dict[str, ReadingStr]] = Field(default_factory=dict)


class GenerateCfg(Frozen):
    """Buildings drawn with the study version's world seed (never per request)."""

    buildings: int = Field(ge=1, le=200)
    threat_counts: dict[Slug, int] | None = Field(
        default=None,
        description="Exact number per threat (the rest are 'none'); else i.i.d. prior.",
    )
    safe_start: int = Field(
        default=0, ge=0, description="No robot error in this many first buildings (error schedule)."
    )
    area: Slug | None = Field(
        default=None, description="Draw the buildings only from the town's places in this area (default: anywhere)."
    )


class MissionCfg(Frozen):
    id: Slug
    name: str
    briefing: str = ""
    buildings: list[BuildingCfg] | None = None
    generate: GenerateCfg | None = None
    start: int = Field(default=0, ge=0, description="Index of the building the robot starts at.")

    @model_validator(mode="after")
    def _one_source(self) -> MissionCfg:
        if (self.buildings is None) == (self.generate is None):
            raise ValueError("a mission has either 'buildings' (scripted) or 'generate', not both")
        n = len(self.buildings) if self.buildings is not None else self.generate.buildings  # type: ignore[union-attr]
        if self.start >= n:
            raise ValueError(f"start {self.start} is past the last building (there are {n})")
        return self


class RouteCfg(Frozen):
    mode: str = Field(default="scripted", pattern="^(scripted|lookahead|directed)$")
    horizon: int = Field(default=2, ge=1, le=6)
    speed: float = Field(default=100.0, gt=0, description="Map units per simulated minute.")
