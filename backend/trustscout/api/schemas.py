"""Request and response bodies of the participant API (see docs/participant-api.md).

Steps are open JSON objects (their fields depend on ``kind``); the fields every step has
are declared so the OpenAPI document describes them.  No schema here has a field for a
building's hidden threat before the choice: ``outcome`` steps are the only place it appears.

Request bodies are closed (an unknown field is a 422, so nothing unread is stored) and
every string, list and number is bounded; a step's payload is checked per kind by
``study.payloads``.  README "Security" lists the limits.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictStr

from trustscout.study.payloads import MAX_CLOCK_MS, SAFE_INT, Scalar

#: A recruitment link's query parameter: a name and a value of at most 200 characters.
ParamName = Annotated[str, Field(min_length=1, max_length=64)]
ParamValue = Annotated[str, Field(max_length=200)] | Annotated[int, Field(ge=-SAFE_INT, le=SAFE_INT)]
ClientMs = Annotated[float, Field(ge=0, le=MAX_CLOCK_MS, allow_inf_nan=False)]


class Closed(BaseModel):
    # strict: a field of another JSON type is refused, not converted ("1" or true is no seq)
    model_config = ConfigDict(extra="forbid", strict=True)


class Screen(Closed):
    width: int = Field(ge=0, le=100_000)
    height: int = Field(ge=0, le=100_000)


class StepOut(BaseModel):
    model_config = ConfigDict(extra="allow")

    seq: int
    kind: str


class ArriveIn(Closed):
    study: str = Field(min_length=1, max_length=64)
    params: dict[ParamName, ParamValue] = Field(default_factory=dict, max_length=50)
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
    #: Present (true) only for a test session.
    test: bool | None = None


class CurrentOut(BaseModel):
    step: StepOut
    ui: dict[str, str]
    test: bool | None = None


class JumpIn(Closed):
    """Test sessions only: skip ahead to a mission (``seq`` is the step on screen)."""

    seq: int = Field(ge=1, le=1_000_000)
    mission: int = Field(ge=0, le=10_000)


class MissionEntry(BaseModel):
    index: int
    id: str
    name: str
    practice: bool
    state: Literal["played", "current", "skipped", "open"]
    can_jump: bool


class MissionsOut(BaseModel):
    seq: int
    missions: list[MissionEntry]
    #: Why no mission can be jumped to now (None: the open ones can).
    reason: str | None


class JumpOut(BaseModel):
    step: StepOut


class SubmitIn(Closed):
    seq: int = Field(ge=1, le=1_000_000)
    kind: str = Field(min_length=1, max_length=32)
    payload: dict[str, Any] = Field(default_factory=dict, max_length=20,
                                    description="Fields per kind: docs/participant-api.md (checked by study.payloads).")


class SubmitOut(BaseModel):
    step: StepOut
    result: dict[str, Any] | None


class QuestionIn(Closed):
    seq: int = Field(ge=1, le=1_000_000)
    question: str = Field(min_length=1, max_length=64)
    client_time: ClientMs | None = None


class QuestionOut(BaseModel):
    answer: str


class EventIn(Closed):
    type: Literal["focus", "blur", "visibility", "page"]
    at: ClientMs | None = None
    data: dict[Annotated[StrictStr, Field(max_length=64)], Scalar] = Field(default_factory=dict, max_length=20)


class EventsIn(Closed):
    events: list[EventIn] = Field(max_length=200)


class WithdrawIn(Closed):
    """No fields: the browser sends ``{}``; anything else is refused rather than ignored."""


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
