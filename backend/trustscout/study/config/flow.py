"""Config of the mission flow: trust probes, predictions, report display, idle timeout."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from trustscout.study.config.base import Frozen

ProbeTrigger = Literal["robot_error", "learning"]


class ProbesCfg(Frozen):
    """In-mission trust probes: after every ``every``-th building and after events."""

    survey: str
    every: int | None = Field(default=None, ge=1)
    after: list[ProbeTrigger] = Field(default_factory=list)
    in_practice: bool = False


class PredictionCfg(Frozen):
    """Ask the participant to predict the robot's recommendation before it is shown."""

    every: int = Field(default=1, ge=1, description="Before every k-th building.")
    in_practice: bool = False


class FlowCfg(Frozen):
    idle_timeout_minutes: float = Field(default=30, gt=0)
    min_display_ms: int = Field(
        default=0, ge=0, le=60_000, description="The robot's report shows this long before the choice is enabled."
    )
    start_health: float = Field(default=10, ge=0, description="The teammate's health at a mission's start.")
    probes: ProbesCfg | None = None
    prediction: PredictionCfg | None = None
    practice_feedback: bool = True
