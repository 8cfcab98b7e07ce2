"""Config of the mission flow: trust probes, predictions, report display, idle timeout."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from trustscout.study.config.base import Frozen

ProbeTrigger = Literal["robot_error", "learning"]


class ProbesCfg(Frozen):
    """In-mission trust probes: after every ``every``-th building and after events."""

    survey: str = Field(
        description="The id of the survey (under `surveys`) shown as the probe, typically one or "
        "two trust items.",
    )
    every: int | None = Field(
        default=None,
        ge=1,
        description="Show the probe after every k-th building of a mission (after its outcome). "
        "Omitted: only after the events in `after`.",
    )
    after: list[ProbeTrigger] = Field(
        default_factory=list,
        description="Also show the probe after these events: `robot_error` (the robot's advice was "
        "wrong at this building) and `learning` (the robot has just shown an explanation of what "
        "it learned).",
    )
    in_practice: bool = Field(default=False, description="Show probes in the practice mission too.")


class PredictionCfg(Frozen):
    """Ask the participant to predict the robot's recommendation before it is shown."""

    every: int = Field(
        default=1,
        ge=1,
        description="Ask for a prediction before every k-th building of a mission (1: at every "
        "building).",
    )
    in_practice: bool = Field(
        default=False,
        description="Ask for predictions in the practice mission too.",
    )


class FlowCfg(Frozen):
    idle_timeout_minutes: float = Field(
        default=30,
        gt=0,
        description="Minutes without any activity after which a session expires: its place in its "
        "condition is freed, and a participant who comes back sees the `expired` text and code.",
    )
    min_display_ms: int = Field(
        default=0,
        ge=0,
        le=60_000,
        description="Milliseconds the robot's report stays on screen before the gear/no-gear "
        "buttons can be pressed (0: at once).",
    )
    start_health: float = Field(
        default=10,
        ge=0,
        description="The teammate's health at the start of each mission, shown to the participant; "
        "each injury takes `rewards.injury_health` from it.",
    )
    probes: ProbesCfg | None = Field(
        default=None,
        description="Trust probes: a short survey during missions, after every k-th building and "
        "after chosen events. Omitted: no probes.",
    )
    prediction: PredictionCfg | None = Field(
        default=None,
        description="Before the robot reports, ask the participant what it will recommend. "
        "Omitted: no predictions.",
    )
    practice_feedback: bool = Field(
        default=True,
        description="Not used at present: the practice mission shows the outcome of each building "
        "like every mission, whatever this says.",
    )
