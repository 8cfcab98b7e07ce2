"""Recruitment, assignment, bonus and exclusion rules.

Outcome codes: each way a session can end has its own completion code and redirect URL
(a Prolific "screened out" code differs from the "completed" one).  Exclusion rules are
applied at export and reported; they never delete data.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from trustscout.study.config.base import Frozen

Platform = Literal["prolific", "mturk", "label", "any"]
OUTCOMES = ("completed", "declined", "screened_out", "failed_checks", "expired", "withdrawn")

#: Link parameters by platform; the first is the external id.
PLATFORM_PARAMS: dict[str, tuple[str, ...]] = {
    "prolific": ("PROLIFIC_PID", "STUDY_ID", "SESSION_ID"),
    "mturk": ("workerId", "assignmentId", "hitId"),
    "label": ("label",),
}


class OutcomeCfg(Frozen):
    code: str | None = None
    redirect_url: str | None = Field(default=None, pattern=r"^https?://")


class RecruitmentCfg(Frozen):
    platform: Platform = "any"
    completed: OutcomeCfg = Field(default_factory=OutcomeCfg)
    declined: OutcomeCfg | None = Field(default=None, description="Default: as screened_out.")
    screened_out: OutcomeCfg = Field(default_factory=OutcomeCfg)
    failed_checks: OutcomeCfg | None = Field(default=None, description="Default: as screened_out.")
    expired: OutcomeCfg = Field(default_factory=OutcomeCfg)
    withdrawn: OutcomeCfg = Field(default_factory=OutcomeCfg)

    def outcome(self, name: str) -> OutcomeCfg:
        value = getattr(self, name)
        if value is None:
            return self.screened_out
        return value  # type: ignore[no-any-return]


class AssignmentCfg(Frozen):
    """Balanced: least-filled cell over completed + in-progress sessions (not abandoned)."""

    strategy: Literal["balanced", "random", "fixed"] = "balanced"
    condition: str | None = Field(default=None, description="The cell for strategy 'fixed'.")
    target_n: int | None = Field(default=None, ge=1, description="Stop accepting after N.")

    @model_validator(mode="after")
    def _fixed(self) -> AssignmentCfg:
        if self.strategy == "fixed" and not self.condition:
            raise ValueError("strategy 'fixed' needs 'condition'")
        return self


class BonusCfg(Frozen):
    """A performance bonus, stated to participants in the instructions (``text``)."""

    text: str
    currency: str = "GBP"
    base: float = Field(default=0.0, ge=0)
    per_correct_decision: float = Field(default=0.0, ge=0)
    per_uninjured_building: float = Field(default=0.0, ge=0)
    maximum: float | None = Field(default=None, ge=0)


class ExclusionCfg(Frozen):
    id: str
    rule: Literal["failed_attention_checks", "idle_longer_than", "quiz_failed",
                  "failed_manipulation_checks", "incomplete"]
    max_failures: int = Field(default=0, ge=0)
    seconds: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _seconds(self) -> ExclusionCfg:
        if self.rule == "idle_longer_than" and self.seconds is None:
            raise ValueError("rule idle_longer_than needs 'seconds'")
        return self
