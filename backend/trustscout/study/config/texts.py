"""Study texts a participant reads: consent, instructions, debrief, outcomes, interface.

Telling participants "the robot learns" is itself a manipulation, so instructions (and the
debrief, which must reveal condition-specific deception such as a deliberately broken
sensor) can be overridden per condition or factor level with ``variants``: the first
variant whose ``when`` matches the participant's cell and sets a text wins.  The consent
text cannot vary: the condition is assigned when the participant consents.
"""

from __future__ import annotations

from collections.abc import Mapping

from pydantic import Field, field_validator, model_validator

from trustscout.study.config.base import Frozen

#: Default labels of the on-demand questions, by the template id that answers them.
DEFAULT_QUESTION_LABELS: dict[str, str] = {
    "Omega": "Why this recommendation?",
    "S": "How sure are you?",
    "O": "How reliable are your sensors?",
    "learned_update": "What have you learned?",
    "why_not": "Why not the other choice?",
    "R": "What is at stake for me?",
    "P": "How likely am I to be injured?",
    "policy_readings": "When do you recommend gear?",
    "policy_belief": "When do you recommend gear?",
    "data": "What have you seen so far?",
    "counterfactual": "What would change your mind?",
    # Without a label the button would show the template id itself ("matched_model").
    "matched_model": "How do you describe your sensors?",
    "Q": "How much better is this choice?",
    "Q_belief": "How much better is this choice?",
    "Q_readings": "How much better is this choice?",
    "compliance_model": "What do you expect me to do?",
    "A": "Why did you go to this building?",
}

DEFAULT_UI: dict[str, str] = {
    "next": "Continue",
    "submit": "Submit",
    "accept": "I agree to take part",
    "decline": "I do not agree",
    "gear": "Enter with protective gear",
    "no_gear": "Enter without protective gear",
    "predict_gear": "It will recommend protective gear",
    "predict_no_gear": "It will recommend going in without gear",
    "withdraw": "Withdraw from the study",
    "withdraw_confirm": "Do you really want to withdraw? Your answers will not be used.",
    "ask_robot": "Ask the robot",
    "retry": "Try again",
    "network_error": "The connection was interrupted. Retrying…",
    "switch_device": "Please switch to a larger screen (a laptop or desktop computer) and open the link again.",
    "building_of": "Building {k} of {n}",
    "minutes": "Mission time",
    "health": "Health",
    "move_prompt": "Choose the next building for the robot to search.",
    "prediction_prompt": "Before the robot reports: what do you think it will recommend?",
}

TEXT_FIELDS = ("consent", "instructions", "debrief", "withdraw_offer")


class TextVariant(Frozen):
    """Texts for the cells whose factor levels (or ``condition`` id) match ``when``."""

    when: dict[str, str] = Field(min_length=1)
    consent: str | None = None
    instructions: str | None = None
    debrief: str | None = None
    withdraw_offer: str | None = None

    @field_validator("consent")
    @classmethod
    def _same_consent(cls, value: str | None) -> str | None:
        if value is not None:
            raise ValueError("the consent text cannot vary by condition: the condition is assigned "
                             "when the participant consents, so everyone reads texts.consent")
        return value

    @model_validator(mode="after")
    def _sets_something(self) -> TextVariant:
        if all(getattr(self, f) is None for f in TEXT_FIELDS):
            raise ValueError(f"a variant must set at least one of {', '.join(TEXT_FIELDS)}")
        return self


class TextsCfg(Frozen):
    consent_title: str = "Consent to take part"
    consent: str = "This is a research study. Taking part is voluntary."
    instructions_title: str = "Instructions"
    instructions: str = (
        "You will search buildings together with a robot scout. Entering a dangerous building "
        "without protective gear injures you."
    )
    debrief_title: str = "Thank you"
    debrief: str = "Thank you for taking part."
    withdraw_offer: str = (
        "If you now wish to withdraw your data from the study, you can do so below; "
        "you will still be paid."
    )
    eligibility_title: str = "Before we begin"
    eligibility: str = "Please answer a few questions first."
    quiz_title: str = "Check your understanding"
    quiz: str = "Please answer these questions about the instructions."
    completion: str = "You have completed the study. Thank you!"
    declined: str = "You chose not to take part. Thank you for your time."
    screened_out: str = "Unfortunately you cannot take part in this study."
    full: str = "This study is full. Thank you for your interest."
    failed_checks: str = "Unfortunately your answers did not meet the study's requirements."
    withdrawn: str = "You have withdrawn from the study. Your answers will not be used."
    expired: str = "Your session expired because it was idle for too long."
    already_participated: str = (
        "Our records show that this recruitment id has already taken part in this study, "
        "or started it in another browser. Each person can take part only once. To continue "
        "a session you started, open the study in the same browser, or use the link from "
        "your recruitment site again (it carries your session)."
    )
    contact: str | None = Field(default=None, max_length=500,
                                description="Who participants can write to (shown on refusal pages).")
    robot_name: str = "Scout"
    variants: list[TextVariant] = Field(default_factory=list)
    questions: dict[str, str] = Field(
        default_factory=dict, description="Labels of on-demand questions by template id."
    )
    ui: dict[str, str] = Field(default_factory=dict, description="Interface strings (overrides).")

    def for_cell(self, name: str, factors: Mapping[str, str]) -> str:
        """The text ``name`` for a cell (``factors`` includes ``condition``)."""
        for v in self.variants:
            text = getattr(v, name)
            if text is not None and all(factors.get(k) == val for k, val in v.when.items()):
                return str(text)
        return str(getattr(self, name))

    def question_label(self, template_id: str) -> str:
        return self.questions.get(template_id) or DEFAULT_QUESTION_LABELS.get(template_id, template_id)

    def ui_strings(self) -> dict[str, str]:
        return {**DEFAULT_UI, **self.ui}
