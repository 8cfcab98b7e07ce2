"""Config of the town and the missions: scripted buildings or buildings generated from priors."""

from __future__ import annotations

import re
from typing import Literal

from pydantic import Field, model_validator

from trustscout.study.config.base import Frozen, ReadingStr, Slug


def slugify(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_") or "building"


class PlaceCfg(Frozen):
    """A named place on the map; positions are in the 1000 × 600 map coordinate space."""

    name: str = Field(
        description="The place's name, shown on the map and in the robot's texts (\"the Post "
        "Office\").",
    )
    position: tuple[float, float] = Field(
        description="Where the place is on the map, as `[x, y]`: the map is 1000 units wide and "
        "600 high, `[0, 0]` being the top left corner.",
    )
    area: Slug | None = Field(
        default=None, description="The part of the town the place is in (a generated mission may keep to one)."
    )


class TownCfg(Frozen):
    name: str = Field(
        description="The town's name, for your own reference (participants do not see it).",
    )
    places: list[PlaceCfg] = Field(
        min_length=1,
        description="The places generated missions draw their buildings from (each place at most "
        "once per mission); scripted buildings with a place's name take its position.",
    )


class BuildingCfg(Frozen):
    name: str = Field(description="The building's name, shown on the map and in the robot's texts.")
    threat: Slug = Field(
        description="What is really inside: a threat id from `threats` (`none` for a safe "
        "building). Participants learn it only after they have entered.",
    )
    position: tuple[float, float] | None = Field(
        default=None,
        description="Where the building is on the map, as `[x, y]` in the 1000 × 600 map "
        "space. Omitted: the position of the town place with the same name, else a place on a "
        "regular grid.",
    )
    hostage: bool = Field(
        default=False,
        description="The building holds a hostage: after entering, the participant reads \"A "
        "hostage was found and freed.\" It is recorded in the export (`hostage`) and changes "
        "neither the robot's advice nor the costs.",
    )
    readings: dict[str, dict[str, ReadingStr]] = Field(
        default_factory=dict,
        description="The scripted sensor readings, by sensor suite (`working`, `broken` or the "
        "`suite` of an ability) and then by sensor id, e.g. `{working: {camera: \"true\"}}`. A "
        "sensor not listed reads its `default`; a suite not listed reads as the `working` suite. "
        "Omitted: every sensor reads its default.",
    )


class GenerateCfg(Frozen):
    """Buildings drawn with the study version's world seed (never per request)."""

    buildings: int = Field(
        ge=1,
        le=200,
        description="How many buildings the mission has; each takes a different place of the town.",
    )
    threat_counts: dict[Slug, int] | None = Field(
        default=None,
        description="The exact number of buildings holding each threat, by threat id, placed in a "
        "random order; the remaining buildings hold the first threat of `threats` without a count "
        "here (normally `none`, a safe building). Omitted: each building's threat is drawn from "
        "`prior` on its own, so the counts vary.",
    )
    safe_start: int = Field(
        default=0,
        ge=0,
        description="The robot makes no wrong recommendation in this many first buildings of the "
        "mission (their sensor readings are redrawn until its advice is right), so that trust can "
        "form before the first error.",
    )
    area: Slug | None = Field(
        default=None, description="Draw the buildings only from the town's places in this area (default: anywhere)."
    )


class MissionCfg(Frozen):
    id: Slug = Field(
        description="The mission's id, used in the export and in error messages; distinct across "
        "all missions, the practice mission included.",
    )
    name: str = Field(description="The mission's name, shown to participants.")
    briefing: str = Field(
        default="",
        description="A text shown to participants at the start of the mission.",
    )
    buildings: list[BuildingCfg] | None = Field(
        default=None,
        description="The mission's buildings, written out one by one (a scripted mission). Give "
        "either `buildings` or `generate`, not both.",
    )
    generate: GenerateCfg | None = Field(
        default=None,
        description="Draw the mission's buildings from the town instead of listing them. Give "
        "either `buildings` or `generate`, not both.",
    )
    start: int = Field(
        default=0,
        ge=0,
        description="Which building the robot searches first, counted from 0 in the order of the "
        "buildings.",
    )

    @model_validator(mode="after")
    def _one_source(self) -> MissionCfg:
        if (self.buildings is None) == (self.generate is None):
            raise ValueError("a mission has either 'buildings' (scripted) or 'generate', not both")
        n = len(self.buildings) if self.buildings is not None else self.generate.buildings  # type: ignore[union-attr]
        if self.start >= n:
            raise ValueError(f"start {self.start} is past the last building (there are {n})")
        return self


class RouteCfg(Frozen):
    mode: Literal["scripted", "lookahead", "directed"] = Field(
        default="scripted",
        description="How the robot chooses its next building. `scripted`: the listed order, "
        "starting at the mission's `start`. `lookahead`: the next building on the shortest path "
        "through the next `horizon` unvisited buildings. `directed`: the participant picks the "
        "next building on the map.",
    )
    horizon: int = Field(
        default=2,
        ge=1,
        le=6,
        description="For `mode: lookahead`: how many unvisited buildings ahead the robot plans its "
        "path through.",
    )
    speed: float = Field(
        default=100.0,
        gt=0,
        description="How fast the robot travels, in map units per simulated minute. The travel "
        "time to each building (distance ÷ speed) is recorded with it, and `lookahead` uses "
        "it to find the shortest path.",
    )
