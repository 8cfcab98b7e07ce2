"""The study config: one frozen object parsed once from YAML at the edge.

Field-level rules live on the models; rules that relate sections (a sensor table naming a
threat, a factor level naming an ability) live in ``references`` so that each problem is
reported at its own field path.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Literal

from pydantic import Field

from trustscout.domain.explanation.learning_templates import LEARNING_TEMPLATES
from trustscout.domain.explanation.templates import POMDP_TEMPLATES
from trustscout.study.config.base import Frozen, Language, Probability, Slug
from trustscout.study.config.base import Loc as Loc  # re-exported: loader, validation
from trustscout.study.config.design import DesignCfg, enumerate_cells
from trustscout.study.config.eligibility import EligibilityCfg
from trustscout.study.config.flow import FlowCfg
from trustscout.study.config.learning import LearningCfg, learning_levels, learning_references
from trustscout.study.config.recruitment import (
    AssignmentCfg,
    BonusCfg,
    ExclusionCfg,
    RecruitmentCfg,
)
from trustscout.study.config.robot import (
    AbilityCfg,
    ExplanationSetCfg,
    RewardCfg,
    SensorCfg,
    TableOverride,
    ThreatCfg,
)
from trustscout.study.config.surveys import PlacementsCfg, QuizCfg, SurveyCfg
from trustscout.study.config.texts import TextsCfg
from trustscout.study.config.world import MissionCfg, RouteCfg, TownCfg

#: Factor names with a meaning to the robot; any other factor only labels cells.
ROLE_FACTORS = ("ability", "explanation", "acknowledgement", "embodiment", "learning")
YES_NO = ("yes", "no")
EMBODIMENTS = ("robot", "dog")


class StudyConfig(Frozen):
    slug: Slug
    title: str
    description: str = ""
    language: Language = "en"
    world_seed: int = Field(default=1, ge=0, description="Seeds generated buildings and readings.")
    threats: list[ThreatCfg] = Field(min_length=2)
    prior: dict[Slug, Probability]
    sensors: dict[Slug, SensorCfg] = Field(min_length=1)
    rewards: RewardCfg
    abilities: dict[Slug, AbilityCfg] = Field(default_factory=lambda: {"good": AbilityCfg()})
    explanation_sets: dict[Slug, ExplanationSetCfg] = Field(
        default_factory=lambda: {"none": ExplanationSetCfg()}
    )
    templates: dict[str, str] = Field(
        default_factory=dict, description="Overrides of template text by template id."
    )
    route: RouteCfg = Field(default_factory=RouteCfg)
    carry_over: Literal["fresh", "across_missions"] = Field(
        default="fresh",
        description="A fresh robot each mission (2016) or one robot learning across missions. "
        "The practice mission never trains the robot.",
    )
    town: TownCfg | None = None
    practice: MissionCfg | None = None
    learning: dict[Slug, LearningCfg] = Field(
        default_factory=dict,
        description="Learning setups the 'learning' factor's levels name (none, model_based and "
        "model_free exist with defaults).",
    )
    practice_levels: dict[str, str] = Field(
        default_factory=dict,
        description="Factor levels of the practice robot, the same in every condition "
        "(factors not given take their defaults: first ability and explanation set, no "
        "acknowledgement, robot embodiment, no learning).",
    )
    missions: list[MissionCfg] = Field(min_length=1)
    design: DesignCfg = Field(default_factory=DesignCfg)
    texts: TextsCfg = Field(default_factory=TextsCfg)
    eligibility: EligibilityCfg = Field(default_factory=EligibilityCfg)
    surveys: list[SurveyCfg] = Field(default_factory=list)
    placements: PlacementsCfg = Field(default_factory=PlacementsCfg)
    quiz: QuizCfg | None = None
    flow: FlowCfg = Field(default_factory=FlowCfg)
    assignment: AssignmentCfg = Field(default_factory=AssignmentCfg)
    recruitment: RecruitmentCfg = Field(default_factory=RecruitmentCfg)
    bonus: BonusCfg | None = None
    exclusions: list[ExclusionCfg] = Field(default_factory=list)

    def survey(self, survey_id: str) -> SurveyCfg:
        for s in self.surveys:
            if s.id == survey_id:
                return s
        raise KeyError(survey_id)

    def template_ids(self) -> set[str]:
        return set(POMDP_TEMPLATES) | set(LEARNING_TEMPLATES) | set(self.templates)

    def all_missions(self) -> list[MissionCfg]:
        return ([self.practice] if self.practice else []) + list(self.missions)


def references(cfg: StudyConfig) -> Iterator[tuple[Loc, str]]:
    """Cross-section problems as ``(field path, message)``."""
    threats = [t.id for t in cfg.threats]
    if "none" not in threats:
        yield ("threats",), "threat types must include 'none'"
    if len(set(threats)) != len(threats):
        yield ("threats",), "threat ids must be distinct"
    if set(cfg.prior) != set(threats):
        yield ("prior",), f"prior must give exactly the threats {threats}, got {sorted(cfg.prior)}"
    elif abs(sum(cfg.prior.values()) - 1) > 1e-9:
        yield ("prior",), f"prior must sum to 1, sums to {sum(cfg.prior.values()):g}"
    for sid, sensor in cfg.sensors.items():
        for i, t in enumerate(sensor.detects):
            if t not in threats:
                yield ("sensors", sid, "detects", i), f"unknown threat {t!r}"
        yield from _table_rows(("sensors", sid, "table"), sensor.table, threats, full=True)
    for aid, ability in cfg.abilities.items():
        for part in ("true_model", "believed_model"):
            yield from _override(("abilities", aid, part), getattr(ability, part), cfg, threats)
        for mission in cfg.all_missions():
            if (
                mission.buildings
                and any(b.readings for b in mission.buildings)
                and not any(ability.suite in b.readings for b in mission.buildings)
                and ability.suite != "working"
            ):
                yield ("abilities", aid, "suite"), (
                    f"no building of mission {mission.id!r} has scripted readings for suite "
                    f"{ability.suite!r}"
                )
    known_templates = cfg.template_ids()
    for eid, es in cfg.explanation_sets.items():
        for part in ("shows", "on_demand"):
            for i, tid in enumerate(getattr(es, part)):
                if tid not in known_templates:
                    yield ("explanation_sets", eid, part, i), (
                        f"unknown template id {tid!r}; known: {', '.join(sorted(known_templates))}"
                    )
    yield from _missions(cfg, threats)
    yield from _design(cfg)
    yield from learning_references(cfg)
    yield from study_references(cfg)


def _table_rows(loc: Loc, table: dict[str, dict[str, float]], threats: list[str], full: bool) -> Iterator[tuple[Loc, str]]:
    for key in table:
        if key != "otherwise" and key not in threats:
            yield (*loc, key), f"unknown threat {key!r} (use a threat id or 'otherwise')"
    if full and "otherwise" not in table and set(threats) - set(table):
        yield loc, f"no row for {sorted(set(threats) - set(table))}; add them or an 'otherwise' row"


def _override(loc: Loc, override: TableOverride, cfg: StudyConfig, threats: list[str]) -> Iterator[tuple[Loc, str]]:
    for sid, table in override.items():
        if sid not in cfg.sensors:
            yield (*loc, sid), f"unknown sensor {sid!r}"
            continue
        readings = cfg.sensors[sid].readings
        yield from _table_rows((*loc, sid), table, threats, full=False)
        for key, row in table.items():
            if set(row) != set(readings):
                yield (*loc, sid, key), f"row must give every reading {readings}, got {sorted(row)}"
            elif abs(sum(row.values()) - 1) > 1e-9 or any(p < 0 or p > 1 for p in row.values()):
                yield (*loc, sid, key), "row must be probabilities summing to 1"


def _missions(cfg: StudyConfig, threats: list[str]) -> Iterator[tuple[Loc, str]]:
    ids = [m.id for m in cfg.all_missions()]
    if len(set(ids)) != len(ids):
        yield ("missions",), "mission ids must be distinct (the practice mission included)"
    places = len(cfg.town.places) if cfg.town else 0
    located: list[tuple[Loc, MissionCfg]] = [(("practice",), cfg.practice)] if cfg.practice else []
    located += [(("missions", i), m) for i, m in enumerate(cfg.missions)]
    for key, mission in located:
        if mission.generate is not None:
            gen = mission.generate
            if cfg.town is None:
                yield (*key, "generate"), "generated buildings take their names from 'town'; add a town"
            elif gen.area is not None:
                areas = sorted({p.area for p in cfg.town.places if p.area})
                in_area = sum(1 for p in cfg.town.places if p.area == gen.area)
                if not in_area:
                    yield (*key, "generate", "area"), (f"no town place is in area {gen.area!r}; areas: "
                                                       f"{', '.join(areas) or 'none (give places an area)'}")
                elif gen.buildings > in_area:
                    yield (*key, "generate", "buildings"), f"area {gen.area!r} has only {in_area} places"
            elif gen.buildings > places:
                yield (*key, "generate", "buildings"), f"the town has only {places} places"
            for t in gen.threat_counts or {}:
                if t not in threats:
                    yield (*key, "generate", "threat_counts", t), f"unknown threat {t!r}"
            if gen.threat_counts and sum(gen.threat_counts.values()) > gen.buildings:
                yield (*key, "generate", "threat_counts"), "more threats than buildings"
            continue
        for b_i, b in enumerate(mission.buildings or []):
            bloc = (*key, "buildings", b_i)
            if b.threat not in threats:
                yield (*bloc, "threat"), f"unknown threat {b.threat!r}; known: {', '.join(threats)}"
            for suite, readings in b.readings.items():
                for sid, reading in readings.items():
                    if sid not in cfg.sensors:
                        yield (*bloc, "readings", suite, sid), f"unknown sensor {sid!r}"
                    elif reading not in cfg.sensors[sid].readings:
                        yield (*bloc, "readings", suite, sid), (
                            f"{sid} cannot read {reading!r}; it reads {', '.join(cfg.sensors[sid].readings)}"
                        )


def _design(cfg: StudyConfig) -> Iterator[tuple[Loc, str]]:
    allowed: dict[str, tuple[str, ...]] = {
        "ability": tuple(cfg.abilities),
        "explanation": tuple(cfg.explanation_sets),
        "acknowledgement": YES_NO,
        "embodiment": EMBODIMENTS,
        "learning": learning_levels(cfg),
    }
    for part in ("between", "within"):
        for factor, levels in getattr(cfg.design, part).items():
            if factor in allowed:
                for i, level in enumerate(levels):
                    if level not in allowed[factor]:
                        yield ("design", part, factor, i), (
                            f"{factor} level {level!r} is not defined; defined: {', '.join(allowed[factor])}"
                        )


def study_references(cfg: StudyConfig) -> Iterator[tuple[Loc, str]]:
    """Surveys, placements, probes, texts and assignment naming things that exist."""
    survey_ids = [s.id for s in cfg.surveys]
    if len(set(survey_ids)) != len(survey_ids):
        yield ("surveys",), "survey ids must be distinct"
    for part in ("pre", "post_mission", "after_practice", "post"):
        for i, sid in enumerate(getattr(cfg.placements, part)):
            if sid not in survey_ids:
                yield ("placements", part, i), f"unknown survey {sid!r}; surveys: {', '.join(survey_ids) or '(none)'}"
    if cfg.flow.probes and cfg.flow.probes.survey not in survey_ids:
        yield ("flow", "probes", "survey"), f"unknown survey {cfg.flow.probes.survey!r}"
    for s_i, survey in enumerate(cfg.surveys):
        for i_i, item in enumerate(survey.items):
            if item.type == "sensor_estimate" and item.sensor not in cfg.sensors:
                yield ("surveys", s_i, "items", i_i, "sensor"), f"unknown sensor {item.sensor!r}"
    factors = {**cfg.design.between, **cfg.design.within}
    cell_ids = [c.id for c in enumerate_cells(cfg.design)]
    for v_i, variant in enumerate(cfg.texts.variants):
        for key, value in variant.when.items():
            loc: Loc = ("texts", "variants", v_i, "when", key)
            if key == "condition":
                if value not in cell_ids:
                    yield loc, f"unknown condition {value!r}"
            elif key not in factors:
                yield loc, f"unknown factor {key!r}; factors: {', '.join(factors) or '(none)'}"
            elif key in cfg.design.between and value not in factors[key]:
                yield loc, f"{key} has no level {value!r}; levels: {', '.join(factors[key])}"
    for key, value in cfg.practice_levels.items():
        if key not in ROLE_FACTORS:
            yield ("practice_levels", key), f"practice levels set robot factors: {', '.join(ROLE_FACTORS)}"
        elif key in ("ability", "explanation"):
            defined = cfg.abilities if key == "ability" else cfg.explanation_sets
            if value not in defined:
                yield ("practice_levels", key), f"{key} {value!r} is not defined"
    known = cfg.template_ids()
    for tid in cfg.texts.questions:
        if tid not in known:
            yield ("texts", "questions", tid), f"unknown template id {tid!r}"
    if cfg.assignment.strategy == "fixed" and cfg.assignment.condition not in cell_ids:
        yield ("assignment", "condition"), f"unknown condition {cfg.assignment.condition!r}"
    ex_ids = [e.id for e in cfg.exclusions]
    if len(set(ex_ids)) != len(ex_ids):
        yield ("exclusions",), "exclusion ids must be distinct"
    if cfg.bonus is not None and not cfg.bonus.text.strip():
        yield ("bonus", "text"), "state the bonus rule to participants"
