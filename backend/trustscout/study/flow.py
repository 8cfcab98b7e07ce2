"""The participant's path through a study: one transition table, one pure function.

Phases run eligibility → consent → pre-surveys → instructions → quiz → (per mission:
intro → per building: [move] → [prediction] → encounter → outcome → [probe]; then the
mission's surveys) → post-surveys → debrief → completion, with terminal states for
declining, screening out, withdrawing and expiry.

``TABLE[phase][event]`` is the next phase; anything else is an ``IllegalStep`` and the
position is left unchanged.  A phase with nothing to do for this study (no pre-surveys,
no quiz, a scripted route without ``move``) is passed through by its ``skip`` event, so
the table stays the single source of what may follow what.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import StrEnum

from trustscout.study.config.schema import StudyConfig


class Phase(StrEnum):
    ELIGIBILITY = "eligibility"
    CONSENT = "consent"
    PRE_SURVEY = "pre_survey"
    INSTRUCTIONS = "instructions"
    QUIZ = "quiz"
    MISSION_INTRO = "mission_intro"
    MOVE = "move"
    PREDICTION = "prediction"
    ENCOUNTER = "encounter"
    OUTCOME = "outcome"
    PROBE = "probe"
    MISSION_SURVEY = "mission_survey"
    POST_SURVEY = "post_survey"
    DEBRIEF = "debrief"
    COMPLETION = "completion"
    DECLINED = "declined"
    SCREENED_OUT = "screened_out"
    WITHDRAWN = "withdrawn"
    EXPIRED = "expired"


P = Phase
TERMINAL = frozenset({P.COMPLETION, P.DECLINED, P.SCREENED_OUT, P.WITHDRAWN, P.EXPIRED})

TABLE: dict[Phase, dict[str, Phase]] = {
    P.ELIGIBILITY: {"eligible": P.CONSENT, "ineligible": P.SCREENED_OUT,
                    "small_screen": P.ELIGIBILITY, "skip": P.CONSENT},
    P.CONSENT: {"accept": P.PRE_SURVEY, "decline": P.DECLINED, "full": P.SCREENED_OUT},
    P.PRE_SURVEY: {"next": P.PRE_SURVEY, "done": P.INSTRUCTIONS, "skip": P.INSTRUCTIONS},
    P.INSTRUCTIONS: {"done": P.QUIZ},
    P.QUIZ: {"pass": P.MISSION_INTRO, "retry": P.QUIZ, "fail": P.MISSION_INTRO,
             "fail_out": P.SCREENED_OUT, "skip": P.MISSION_INTRO},
    P.MISSION_INTRO: {"done": P.MOVE},
    P.MOVE: {"done": P.PREDICTION, "skip": P.PREDICTION},
    P.PREDICTION: {"done": P.ENCOUNTER, "skip": P.ENCOUNTER},
    P.ENCOUNTER: {"chosen": P.OUTCOME},
    P.OUTCOME: {"probe": P.PROBE, "next": P.MOVE, "mission_done": P.MISSION_SURVEY},
    P.PROBE: {"next": P.MOVE, "mission_done": P.MISSION_SURVEY},
    P.MISSION_SURVEY: {"next": P.MISSION_SURVEY, "next_mission": P.MISSION_INTRO,
                       "done": P.POST_SURVEY},
    P.POST_SURVEY: {"next": P.POST_SURVEY, "done": P.DEBRIEF, "skip": P.DEBRIEF},
    P.DEBRIEF: {"done": P.COMPLETION},
}
for _phase in TABLE:
    TABLE[_phase].update({"withdraw": P.WITHDRAWN, "expire": P.EXPIRED})


class IllegalStep(ValueError):
    """An event the current phase does not accept."""


@dataclass(frozen=True)
class Position:
    """Where a participant is: the phase plus counters (all 0-based)."""

    phase: Phase = P.ELIGIBILITY
    mission: int = 0        # index into cfg.all_missions() (practice first)
    building: int = 0       # building number within the mission (visit step)
    item: int = 0           # survey index within the phase's survey list
    quiz_attempt: int = 0
    screen_too_small: bool = False

    def to_json(self) -> dict[str, object]:
        return {"phase": self.phase.value, "mission": self.mission, "building": self.building,
                "item": self.item, "quiz_attempt": self.quiz_attempt,
                "screen_too_small": self.screen_too_small}

    @classmethod
    def from_json(cls, data: dict[str, object]) -> Position:
        return cls(Phase(str(data["phase"])), int(data["mission"]), int(data["building"]),  # type: ignore[call-overload]
                   int(data["item"]), int(data["quiz_attempt"]), bool(data["screen_too_small"]))  # type: ignore[call-overload]

    @property
    def terminal(self) -> bool:
        return self.phase in TERMINAL


@dataclass(frozen=True)
class Plan:
    """What a study holds in each phase (derived once from the config)."""

    eligibility: bool
    pre: tuple[str, ...]
    quiz: bool
    mission_sizes: tuple[int, ...]
    practice: bool
    after_practice: tuple[str, ...]
    post_mission: tuple[str, ...]
    post: tuple[str, ...]
    directed: bool
    predict_every: int | None
    predict_in_practice: bool
    probes: bool = field(default=False)

    @classmethod
    def of(cls, cfg: StudyConfig) -> Plan:
        el = cfg.eligibility
        pred = cfg.flow.prediction
        return cls(
            eligibility=bool(el.questions) or el.min_screen is not None,
            pre=tuple(cfg.placements.pre),
            quiz=cfg.quiz is not None,
            mission_sizes=tuple(_size(m) for m in cfg.all_missions()),
            practice=cfg.practice is not None,
            after_practice=tuple(cfg.placements.after_practice),
            post_mission=tuple(cfg.placements.post_mission),
            post=tuple(cfg.placements.post),
            directed=cfg.route.mode == "directed",
            predict_every=pred.every if pred else None,
            predict_in_practice=bool(pred and pred.in_practice),
            probes=cfg.flow.probes is not None,
        )

    def is_practice(self, mission: int) -> bool:
        return self.practice and mission == 0

    def mission_surveys(self, mission: int) -> tuple[str, ...]:
        return self.after_practice if self.is_practice(mission) else self.post_mission

    def surveys(self, pos: Position) -> tuple[str, ...]:
        if pos.phase == P.PRE_SURVEY:
            return self.pre
        if pos.phase == P.POST_SURVEY:
            return self.post
        if pos.phase == P.MISSION_SURVEY:
            return self.mission_surveys(pos.mission)
        return ()

    def predicts(self, mission: int, building: int) -> bool:
        if self.predict_every is None or (self.is_practice(mission) and not self.predict_in_practice):
            return False
        return (building + 1) % self.predict_every == 0 or self.predict_every == 1

    def applies(self, pos: Position) -> bool:
        """False when the phase has nothing to do here (it is then skipped)."""
        ph = pos.phase
        if ph == P.ELIGIBILITY:
            return self.eligibility
        if ph in (P.PRE_SURVEY, P.POST_SURVEY, P.MISSION_SURVEY):
            return pos.item < len(self.surveys(pos))
        if ph == P.QUIZ:
            return self.quiz
        if ph == P.MOVE:
            return self.directed and pos.building > 0
        if ph == P.PREDICTION:
            return self.predicts(pos.mission, pos.building)
        return True

    def sequence_event(self, pos: Position) -> str:
        """After a building or a survey: what comes next in the sequence."""
        if pos.phase in (P.OUTCOME, P.PROBE):
            return "next" if pos.building + 1 < self.mission_sizes[pos.mission] else "mission_done"
        if pos.phase in (P.PRE_SURVEY, P.POST_SURVEY, P.MISSION_SURVEY):
            if pos.item + 1 < len(self.surveys(pos)):
                return "next"
            if pos.phase == P.MISSION_SURVEY:
                return "next_mission" if pos.mission + 1 < len(self.mission_sizes) else "done"
            return "done"
        return "done"

    def skip_event(self, pos: Position) -> str:
        if pos.phase == P.MISSION_SURVEY:
            return "next_mission" if pos.mission + 1 < len(self.mission_sizes) else "done"
        return "skip"


def _size(mission: object) -> int:
    buildings = getattr(mission, "buildings", None)
    if buildings is not None:
        return len(buildings)
    return int(mission.generate.buildings)  # type: ignore[attr-defined]


def fire(plan: Plan, pos: Position, event: str) -> Position:
    """The position after ``event``; phases with nothing to do are passed through."""
    target = TABLE.get(pos.phase, {}).get(event)
    if target is None:
        raise IllegalStep(f"{event!r} is not allowed at {pos.phase.value!r}")
    new = _counters(pos, event, target)
    while not new.terminal and not plan.applies(new):
        new = fire(plan, new, plan.skip_event(new))
    return new


def start(plan: Plan) -> Position:
    pos = Position()
    return pos if plan.applies(pos) else fire(plan, pos, "skip")


def _counters(pos: Position, event: str, target: Phase) -> Position:
    same = target == pos.phase
    if target == P.ELIGIBILITY:
        return replace(pos, screen_too_small=event == "small_screen")
    if target in (P.PRE_SURVEY, P.POST_SURVEY, P.MISSION_SURVEY):
        return replace(pos, phase=target, item=pos.item + 1 if same else 0)
    if target == P.QUIZ:
        return replace(pos, phase=target, quiz_attempt=pos.quiz_attempt + 1 if same else 0)
    if target == P.MISSION_INTRO:
        mission = pos.mission + 1 if pos.phase == P.MISSION_SURVEY else 0
        return replace(pos, phase=target, mission=mission, building=0, item=0)
    if target == P.MOVE and pos.phase in (P.OUTCOME, P.PROBE):
        return replace(pos, phase=target, building=pos.building + 1)
    return replace(pos, phase=target)
