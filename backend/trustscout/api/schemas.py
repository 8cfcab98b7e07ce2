"""Request and response bodies of the participant API (see docs/participant-api.md).

Steps are open JSON objects (their fields depend on ``kind``); the fields every step has
are declared so the OpenAPI document describes them.  No schema here has a field for a
building's hidden threat before the choice: ``outcome`` steps are the only place it appears.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class Screen(BaseModel):
    width: int = Field(ge=0, le=100_000)
    height: int = Field(ge=0, le=100_000)


class StepOut(BaseModel):
    model_config = ConfigDict(extra="allow")

    seq: int
    kind: str


class ArriveIn(BaseModel):
    study: str = Field(min_length=1, max_length=64)
    params: dict[str, str | int] = Field(default_factory=dict, max_length=50)
    screen: Screen | None = None
    #: A preview token (console or ``trustscout token``); without one, ``test`` and
    #: ``simulated`` must stay false (403 otherwise).
    preview: str | None = Field(default=None, max_length=1000)
    test: bool = False
    simulated: bool = False


class ArriveOut(BaseModel):
    token: str
    step: StepOut
    ui: dict[str, str]
    resumed: bool


class CurrentOut(BaseModel):
    step: StepOut
    ui: dict[str, str]


class SubmitIn(BaseModel):
    seq: int = Field(ge=1, le=1_000_000)
    kind: str = Field(min_length=1, max_length=32)
    payload: dict[str, Any] = Field(default_factory=dict)


class SubmitOut(BaseModel):
    step: StepOut
    result: dict[str, Any] | None


class QuestionIn(BaseModel):
    seq: int = Field(ge=1, le=1_000_000)
    question: str = Field(min_length=1, max_length=64)
    client_time: float | None = Field(default=None, allow_inf_nan=False)


class QuestionOut(BaseModel):
    answer: str


class EventIn(BaseModel):
    type: Literal["focus", "blur", "visibility", "page"]
    at: float | None = Field(default=None, allow_inf_nan=False)
    data: dict[str, Any] = Field(default_factory=dict)


class EventsIn(BaseModel):
    events: list[EventIn] = Field(max_length=200)


class WithdrawOut(BaseModel):
    step: StepOut


class StudyInfo(BaseModel):
    slug: str
    title: str
    language: str
    min_screen: Screen | None
    accepting: bool


class Problem(BaseModel):
    detail: str


class Refused(BaseModel):
    detail: str
    #: ``already_participated`` | ``preview_required`` | ``preview_token``
    reason: str
    contact: str | None = None


class ConflictProblem(BaseModel):
    detail: str
    expected_seq: int | None = None
