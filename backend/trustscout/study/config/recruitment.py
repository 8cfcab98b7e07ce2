"""Recruitment, assignment, bonus and exclusion rules.

Outcome codes: each way a session can end has its own completion code and redirect URL
(a Prolific "screened out" code differs from the "completed" one).  Declining consent is
an ending of its own: Prolific expects such a participant to *return* the study (neither
paid nor screened out), so ``declined`` has its own code — on Prolific, a completion code
whose action is "Request return" — and a message asking for the return; the payments list
them under ``return``.  Exclusion rules are applied at export and reported; they never
delete data.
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


#: What a participant who declined reads on a Prolific study without its own ``message``.
PROLIFIC_RETURN = (
    "You chose not to take part, so nothing you entered will be used. Please return your "
    "submission on Prolific so that your place goes to someone else. Thank you for your time."
)


class DeclinedCfg(OutcomeCfg):
    """The declined-consent ending: its code and link, and what the participant reads."""

    message: str | None = Field(
        default=None, max_length=2000,
        description="Shown after declining. Default: a request to return the study on Prolific "
                    "(platform prolific), else texts.declined.")


class RecruitmentCfg(Frozen):
    platform: Platform = "any"
    completed: OutcomeCfg = Field(default_factory=OutcomeCfg)
    declined: DeclinedCfg = Field(
        default_factory=DeclinedCfg,
        description="Declining consent: its own code (not the screen-out one) and message.")
    screened_out: OutcomeCfg = Field(default_factory=OutcomeCfg)
    failed_checks: OutcomeCfg | None = Field(default=None, description="Default: as screened_out.")
    expired: OutcomeCfg = Field(default_factory=OutcomeCfg)
    withdrawn: OutcomeCfg = Field(default_factory=OutcomeCfg)

    def declined_message(self, default: str) -> str:
        """What a participant who declined reads (``default``: the study's ``texts.declined``)."""
        if self.declined.message is not None:
            return self.declined.message
        return PROLIFIC_RETURN if self.platform == "prolific" else default

    def outcome(self, name: str) -> OutcomeCfg:
        value = getattr(self, name)
        if value is None:
            return self.screened_out
        return value  # type: ignore[no-any-return]


class AssignmentCfg(Frozen):
    """Assigned at consent.  Balanced: least-filled cell over completed + in-progress sessions
    (not abandoned); ``target_n`` counts the same sessions."""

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
