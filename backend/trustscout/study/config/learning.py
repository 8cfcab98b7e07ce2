"""Config of learning robots: named learning setups that the ``learning`` factor's levels use.

A level of the ``learning`` factor names an entry of ``learning:``; the levels ``none``,
``model_based`` and ``model_free`` exist even when not listed (with the defaults below).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Literal, Protocol

from pydantic import Field

from trustscout.study.config.base import Frozen, Loc, Slug

BUILT_IN = ("none", "model_based", "model_free")
TENTHS = [k / 10 for k in range(11)]
#: Policy matching keeps a code per candidate: bigger grids would not fit in memory/time.
MAX_CANDIDATES = 2_000_000


class ModelBasedCfg(Frozen):
    update: Literal["counts", "exponential"] = Field(
        default="counts", description="counts: the initial model is worth prior_weight observations."
    )
    prior_weight: float = Field(default=10.0, gt=0, description="Observations the initial model is worth.")
    rate: float = Field(default=0.1, gt=0, le=1, description="Step of the exponential update.")


class ModelFreeCfg(Frozen):
    learning_rate: Literal["constant", "inverse_count"] = Field(
        default="inverse_count", description="inverse_count: Q is the running mean of the targets."
    )
    rate: float = Field(default=0.1, gt=0, le=1, description="The constant learning rate.")
    prior_weight: float = Field(default=5.0, ge=0, description="Targets the initial Q is worth (inverse_count).")
    reward_source: Literal["outcome", "recommendation"] = Field(
        default="recommendation",
        description="outcome: what actually happened (the participant shapes the robot); "
        "recommendation: what the advice earns for the revealed threat (every participant alike).",
    )
    counterfactual: bool = Field(default=True, description="Also update the recommendation not made.")
    exploration: float = Field(
        default=0.0, ge=0, le=1, description="ε-greedy: the share of deliberately other advice (keep 0 with people)."
    )


class GridParameterCfg(Frozen):
    sensor: Slug
    rate: Literal["detect", "false_alarm"]
    values: list[float] = Field(default_factory=lambda: list(TENTHS), min_length=1)


class MatchingCfg(Frozen):
    choose: Literal["calibrated", "closest_to_prior", "most_likely"] = "calibrated"
    parameters: list[GridParameterCfg] = Field(
        default_factory=list,
        description="Sensor rates that vary across candidate models (default: every sensor's "
        "detection and false-alarm rate on 0, 0.1, …, 1).",
    )


class LearningCfg(Frozen):
    mode: Literal["none", "model_based", "model_free"]
    description: str = ""
    model_based: ModelBasedCfg = Field(default_factory=ModelBasedCfg)
    model_free: ModelFreeCfg = Field(default_factory=ModelFreeCfg)
    matching: MatchingCfg = Field(default_factory=MatchingCfg)
    learn_compliance: bool = Field(default=False, description="Learn P(teammate follows); off (seed §4.1).")
    compliance_prior_weight: float = Field(default=10.0, gt=0)
    pre_experience: int = Field(
        default=0, ge=0, le=100_000, description="Simulated buildings before the first mission."
    )


class LearningSections(Protocol):
    """The part of ``schema.StudyConfig`` these functions read: ``schema`` imports this
    module, so this module names only what it needs instead of importing ``schema`` back."""

    @property
    def learning(self) -> Mapping[str, LearningCfg]: ...

    @property
    def sensors(self) -> Mapping[str, object]: ...


def learning_cfg(cfg: LearningSections, level: str) -> LearningCfg:
    if level in cfg.learning:
        return cfg.learning[level]
    if level in BUILT_IN:
        return LearningCfg(mode=level)  # type: ignore[arg-type]
    raise KeyError(level)


def learning_levels(cfg: LearningSections) -> tuple[str, ...]:
    return tuple(dict.fromkeys([*BUILT_IN, *cfg.learning]))


def learning_references(cfg: LearningSections) -> Iterator[tuple[Loc, str]]:
    for name, lc in cfg.learning.items():
        size = 1
        seen: set[tuple[str, str]] = set()
        for i, p in enumerate(lc.matching.parameters):
            loc: Loc = ("learning", name, "matching", "parameters", i)
            if p.sensor not in cfg.sensors:
                yield (*loc, "sensor"), f"unknown sensor {p.sensor!r}; sensors: {', '.join(cfg.sensors)}"
            if (p.sensor, p.rate) in seen:
                yield loc, f"{p.sensor}.{p.rate} is listed twice"
            seen.add((p.sensor, p.rate))
            if any(v < 0 or v > 1 for v in p.values) or len(set(p.values)) != len(p.values):
                yield (*loc, "values"), "values must be distinct rates between 0 and 1"
            size *= len(p.values)
        if not lc.matching.parameters:
            size = len(TENTHS) ** (2 * len(cfg.sensors))
        if lc.mode == "model_free" and size > MAX_CANDIDATES:
            yield ("learning", name, "matching", "parameters"), (
                f"the grid has {size} candidate models; at most {MAX_CANDIDATES} (list fewer values)"
            )
