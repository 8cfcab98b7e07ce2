"""Surveys, their items and where they appear; the comprehension quiz.

Item types: ``likert`` (k points), ``slider`` (0–100 by default), ``tlx`` (NASA-TLX,
0–100 in steps of 5), ``choice``, ``numeric``, ``text`` and ``sensor_estimate`` (the
participant's estimate of a sensor's miss or false-alarm rate, in percent, stored beside
the robot's believed and the true rate at that moment).  A reverse-keyed item is scored
``min + max − x``; a survey scores each subscale by the mean (or sum) of its items.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal, get_args

from pydantic import Field, model_validator

from trustscout.study.config.base import Frozen, Slug

ItemType = Literal["likert", "slider", "tlx", "choice", "numeric", "text", "sensor_estimate"]
#: Every item type, for the export's codebook (declared once, in ``ItemType``).
ITEM_TYPES: tuple[str, ...] = get_args(ItemType)
#: Types answered by a number on the item's own scale: they may be reverse-keyed, and the
#: export keys them and scores them into scales.
SCALE_TYPES: tuple[str, ...] = ("likert", "slider", "tlx", "numeric")
Value = str | int | float | bool


class OptionCfg(Frozen):
    value: str | int
    label: str


class AttentionCfg(Frozen):
    """An attention check: passed when the answer is one of ``expect``."""

    expect: list[str | int | float] = Field(min_length=1)


class ItemCfg(Frozen):
    id: Slug
    type: ItemType
    prompt: str
    required: bool = True
    points: int | None = Field(default=None, ge=2, le=11, description="Likert points.")
    anchors: list[str] = Field(default_factory=list)
    options: list[OptionCfg | str] = Field(default_factory=list)
    multiple: bool = False
    min: float | None = None
    max: float | None = None
    step: float | None = Field(default=None, gt=0)
    integer: bool = False
    unit: str = ""
    max_length: int = Field(default=2000, ge=1, le=20000)
    multiline: bool = True
    sensor: str | None = None
    measure: Literal["miss", "false_alarm"] = "miss"
    reverse: bool = False
    subscale: str | None = None
    attention: AttentionCfg | None = None
    manipulation_check: bool = False
    understanding: bool = False

    @model_validator(mode="after")
    def _shape(self) -> ItemCfg:
        t = self.type
        if t == "likert":
            if self.points is None:
                raise ValueError("a likert item needs 'points'")
            if self.anchors and len(self.anchors) not in (2, self.points):
                raise ValueError(f"give 2 anchors or one per point ({self.points})")
        if t == "choice" and len(self.options) < 2:
            raise ValueError("a choice item needs at least two options")
        if t == "sensor_estimate" and not self.sensor:
            raise ValueError("a sensor_estimate item names its 'sensor'")
        lo, hi = self.bounds()
        if lo is not None and hi is not None and lo >= hi:
            raise ValueError(f"min {lo:g} must be below max {hi:g}")
        if self.reverse and t not in SCALE_TYPES:
            raise ValueError("only likert, slider, tlx and numeric items can be reverse-keyed")
        return self

    def bounds(self) -> tuple[float | None, float | None]:
        if self.type == "likert":
            return 1.0, float(self.points or 2)
        if self.type in ("slider", "tlx", "sensor_estimate"):
            return (self.min if self.min is not None else 0.0,
                    self.max if self.max is not None else 100.0)
        return self.min, self.max

    def grid(self) -> float | None:
        if self.type == "tlx":
            return self.step or 5.0
        if self.type in ("slider", "sensor_estimate"):
            return self.step or 1.0
        if self.type == "likert":
            return 1.0
        return 1.0 if self.integer else self.step

    def client_fields(self, sensor_labels: Mapping[str, str]) -> dict[str, Any]:
        """What the browser needs to draw this type (besides id, type, prompt, required);
        never the scoring or the checks' expected answers."""
        t = self.type
        if t == "likert":
            return {"points": self.points, "anchors": list(self.anchors),
                    "options": [o.model_dump() for o in self.choice_options()]}
        if t in ("slider", "tlx", "sensor_estimate"):
            lo, hi = self.bounds()
            out: dict[str, Any] = {"min": lo, "max": hi, "step": self.grid(), "anchors": list(self.anchors)}
            if t == "sensor_estimate":
                out.update(sensor=self.sensor, sensor_label=sensor_labels.get(self.sensor or "", self.sensor),
                           measure=self.measure)
            return out
        if t == "choice":
            return {"options": [o.model_dump() for o in self.choice_options()], "multiple": self.multiple}
        if t == "numeric":
            return {"min": self.min, "max": self.max, "integer": self.integer, "unit": self.unit}
        if t == "text":
            return {"max_length": self.max_length, "multiline": self.multiline}
        return {}

    def answer_lines(self, sensor_labels: Mapping[str, str]) -> list[str]:
        """How the participant answers, in words (the ethics-board texts): each scale point
        or choice with its label, or the range a number or scale takes."""
        t = self.type
        if t in ("likert", "choice"):
            head = [] if t == "likert" else ["(any of)" if self.multiple else "(one of)"]
            return head + [f"{o.value} = {o.label}" if t == "likert" and o.label else str(o.label or o.value)
                           for o in self.choice_options()]
        lo, hi = self.bounds()
        if t in ("slider", "tlx", "sensor_estimate"):
            line = f"a scale from {lo:g} to {hi:g} in steps of {self.grid():g}"
            if self.anchors:
                line += f", from '{self.anchors[0]}' to '{self.anchors[-1]}'"
            if t == "sensor_estimate":
                rate = "miss rate" if self.measure == "miss" else "false-alarm rate"
                line += f" (percent; the {sensor_labels.get(self.sensor or '', self.sensor)}'s {rate})"
            return [line]
        if t == "numeric":
            unit = f" {self.unit}" if self.unit else ""
            span = (f"from {lo:g} to {hi:g}" if lo is not None and hi is not None else
                    f"of at least {lo:g}" if lo is not None else f"of at most {hi:g}" if hi is not None else "")
            return [f"{'a whole number' if self.integer else 'a number'} {span}{unit}"]
        return [f"free text, up to {self.max_length} characters"]

    def choice_options(self) -> list[OptionCfg]:
        if self.type == "likert":
            k = self.points or 2
            labels = self.anchors if len(self.anchors) == k else [
                self.anchors[0] if (self.anchors and i == 1) else
                self.anchors[-1] if (self.anchors and i == k) else "" for i in range(1, k + 1)
            ]
            return [OptionCfg(value=i, label=labels[i - 1]) for i in range(1, k + 1)]
        return [o if isinstance(o, OptionCfg) else OptionCfg(value=o, label=o) for o in self.options]


class SurveyCfg(Frozen):
    id: Slug
    title: str = ""
    instructions: str = ""
    randomize: bool = Field(default=False, description="Shuffle item order per participant.")
    scoring: Literal["mean", "sum"] = "mean"
    items: list[ItemCfg] = Field(min_length=1)

    @model_validator(mode="after")
    def _distinct(self) -> SurveyCfg:
        ids = [i.id for i in self.items]
        if len(set(ids)) != len(ids):
            raise ValueError("item ids must be distinct within a survey")
        return self


class PlacementsCfg(Frozen):
    pre: list[str] = Field(default_factory=list, description="Survey ids before the instructions.")
    post_mission: list[str] = Field(
        default_factory=list, description="Survey ids after each real mission."
    )
    after_practice: list[str] = Field(default_factory=list)
    post: list[str] = Field(default_factory=list, description="Survey ids at the end.")


class QuizQuestionCfg(Frozen):
    id: Slug
    prompt: str
    options: list[OptionCfg | str] = Field(min_length=2)
    correct: str | int
    feedback: str = ""

    def choice_options(self) -> list[OptionCfg]:
        return [o if isinstance(o, OptionCfg) else OptionCfg(value=o, label=o) for o in self.options]

    @model_validator(mode="after")
    def _correct_is_option(self) -> QuizQuestionCfg:
        if self.correct not in [o.value for o in self.choice_options()]:
            raise ValueError(f"correct answer {self.correct!r} is not one of the options")
        return self


class QuizCfg(Frozen):
    """Comprehension quiz after the instructions: pass with ``min_correct`` right answers."""

    questions: list[QuizQuestionCfg] = Field(min_length=1)
    min_correct: int | None = Field(default=None, ge=0, description="Default: all.")
    attempts: int = Field(default=2, ge=1, le=20)
    on_fail: Literal["continue", "screen_out"] = "continue"

    def needed(self) -> int:
        return len(self.questions) if self.min_correct is None else self.min_correct

    @model_validator(mode="after")
    def _fits(self) -> QuizCfg:
        if self.needed() > len(self.questions):
            raise ValueError(f"min_correct {self.needed()} exceeds the {len(self.questions)} questions")
        return self
