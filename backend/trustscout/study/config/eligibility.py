"""The eligibility screen (age and the like) and the minimum screen size.

Explanations must not look different on a phone in one condition than on a laptop in
another, so every condition shares one minimum screen size.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from trustscout.study.config.base import Frozen
from trustscout.study.config.surveys import ItemCfg


class ScreenCfg(Frozen):
    width: int = Field(ge=1)
    height: int = Field(ge=1)


class EligibilityQuestionCfg(ItemCfg):
    """An eligibility item: eligible when the answer is in ``accept`` or in ``[accept_min, accept_max]``."""

    accept: list[str | int] | None = None
    accept_min: float | None = None
    accept_max: float | None = None

    @model_validator(mode="after")
    def _has_rule(self) -> EligibilityQuestionCfg:
        if self.accept is None and self.accept_min is None and self.accept_max is None:
            raise ValueError("an eligibility question needs 'accept' or 'accept_min'/'accept_max'")
        return self

    def eligible(self, value: object) -> bool:
        if self.accept is not None:
            values = value if isinstance(value, list) else [value]
            return bool(values) and all(v in self.accept for v in values)
        if not isinstance(value, int | float) or isinstance(value, bool):
            return False
        if self.accept_min is not None and value < self.accept_min:
            return False
        return not (self.accept_max is not None and value > self.accept_max)


class EligibilityCfg(Frozen):
    questions: list[EligibilityQuestionCfg] = Field(default_factory=list)
    min_screen: ScreenCfg | None = None
