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
ExclusionRule = Literal[
    "failed_attention_checks", "idle_longer_than", "quiz_failed", "failed_manipulation_checks",
    "incomplete",
]
OUTCOMES = ("completed", "declined", "screened_out", "failed_checks", "expired", "withdrawn")

#: Link parameters by platform; the first is the external id.
PLATFORM_PARAMS: dict[str, tuple[str, ...]] = {
    "prolific": ("PROLIFIC_PID", "STUDY_ID", "SESSION_ID"),
    "mturk": ("workerId", "assignmentId", "hitId"),
    "label": ("label",),
}


class OutcomeCfg(Frozen):
    code: str | None = Field(
        default=None,
        description="The completion code shown to participants who end this way (e.g. Prolific's "
        "code for this outcome). Omitted: no code is shown.",
    )
    redirect_url: str | None = Field(
        default=None,
        pattern=r"^https?://",
        description="The link back to the recruitment site for participants who end this way (e.g. "
        "Prolific's completion link). On completion they are taken there after a short countdown; "
        "the other endings show a button to it. Omitted: no link.",
    )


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
    platform: Platform = Field(
        default="any",
        description="Where participants come from. `prolific` needs `PROLIFIC_PID` in the link "
        "(and keeps `STUDY_ID`, `SESSION_ID`); `mturk` needs `workerId` (and keeps `assignmentId`, "
        "`hitId`); `label` takes an optional `?label=`; `any` takes whichever of these the link "
        "carries. With `prolific` or `mturk`, a link without that id is refused (test and "
        "simulated sessions excepted).",
    )
    completed: OutcomeCfg = Field(
        default_factory=OutcomeCfg,
        description="Code and link for participants who complete the study.",
    )
    declined: DeclinedCfg = Field(
        default_factory=DeclinedCfg,
        description="Code, link and message for participants who do not agree to take part: its "
        "own ending, not the screen-out one. Payments list these participants under `return`.",
    )
    screened_out: OutcomeCfg = Field(
        default_factory=OutcomeCfg,
        description="Code and link for participants who are not eligible, or arrive when the study "
        "is full.",
    )
    failed_checks: OutcomeCfg | None = Field(
        default=None,
        description="Code and link for participants screened out by a failed check (a failed quiz "
        "with `quiz.on_fail: screen_out`). Omitted: those of `screened_out`.",
    )
    expired: OutcomeCfg = Field(
        default_factory=OutcomeCfg,
        description="Code and link for participants whose session expired (idle longer than "
        "`flow.idle_timeout_minutes`).",
    )
    withdrawn: OutcomeCfg = Field(
        default_factory=OutcomeCfg,
        description="Code and link for participants who withdraw from the study.",
    )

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

    strategy: Literal["balanced", "random", "fixed"] = Field(
        default="balanced",
        description="How a new participant's condition is chosen. `balanced`: the least-filled "
        "condition, counting those who completed or are still taking part (ties broken at random). "
        "`random`: any condition with equal chance. `fixed`: always `condition`.",
    )
    condition: str | None = Field(
        default=None,
        description="For `strategy: fixed`: the id of the one condition every participant gets "
        "(see `trustscout study conditions FILE`).",
    )
    target_n: int | None = Field(
        default=None,
        ge=1,
        description="How many participants the study takes: once this many have completed or are "
        "still taking part, new arrivals see the `full` text and get the screened-out code. Test "
        "and simulated sessions do not count. Omitted: no limit.",
    )

    @model_validator(mode="after")
    def _fixed(self) -> AssignmentCfg:
        if self.strategy == "fixed" and not self.condition:
            raise ValueError("strategy 'fixed' needs 'condition'")
        return self


class BonusCfg(Frozen):
    """A performance bonus, stated to participants in the instructions (``text``)."""

    text: str = Field(
        description="The bonus rule as participants read it, shown with the instructions. State "
        "the same rule as the numbers below.",
    )
    currency: str = Field(
        default="GBP",
        description="The currency of the amounts, as a code (`GBP`, `USD`, …); the payments "
        "list is in this currency.",
    )
    base: float = Field(
        default=0.0,
        ge=0,
        description="The bonus every participant who completes the study gets.",
    )
    per_correct_decision: float = Field(
        default=0.0,
        ge=0,
        description="Added for each correct decision in the real missions (gear exactly when a "
        "threat was inside).",
    )
    per_uninjured_building: float = Field(
        default=0.0,
        ge=0,
        description="Added for each building of the real missions entered without injury.",
    )
    maximum: float | None = Field(
        default=None,
        ge=0,
        description="The largest bonus paid. Omitted: no cap.",
    )


class ExclusionCfg(Frozen):
    id: str = Field(
        description="The rule's name; the export gets a column `excl_ID` telling, per participant, "
        "whether the rule applies.",
    )
    rule: ExclusionRule = Field(
        description="What excludes a participant: `failed_attention_checks` (more than "
        "`max_failures` attention items answered wrongly), `failed_manipulation_checks` (the same "
        "for manipulation-check items), `quiz_failed` (the last quiz attempt did not pass), "
        "`idle_longer_than` (a gap of more than `seconds` between two actions), `incomplete` (the "
        "session did not reach the end).",
    )
    max_failures: int = Field(
        default=0,
        ge=0,
        description="For `failed_attention_checks` and `failed_manipulation_checks`: how many "
        "wrong answers are tolerated (0: one wrong answer excludes).",
    )
    seconds: float | None = Field(
        default=None,
        gt=0,
        description="For `idle_longer_than`: the longest gap allowed between two of the "
        "participant's actions, in seconds (needed by that rule).",
    )

    @model_validator(mode="after")
    def _seconds(self) -> ExclusionCfg:
        if self.rule == "idle_longer_than" and self.seconds is None:
            raise ValueError("rule idle_longer_than needs 'seconds'")
        return self
