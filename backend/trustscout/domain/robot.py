"""The robot scout: assess a building, recommend, explain; its state round-trips exactly.

A ``RobotSpec`` is everything fixed by the study config and condition; a ``Robot`` adds
the mutable state (believed observation model, learning data, its own random stream)
that serialises to canonical JSON.  The digest of that JSON identifies a state, so a
replay can prove it met the same robot.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trustscout.domain.belief import posterior
from trustscout.domain.canonical import digest
from trustscout.domain.decision import Decision, Threshold, decide, threshold
from trustscout.domain.explanation.context import assessment_context, sensor_reliability
from trustscout.domain.explanation.render import Explainer
from trustscout.domain.explanation.templates import OUTCOME_TEMPLATES
from trustscout.domain.policy_tree import Node, PolicyMap, build_tree, describe
from trustscout.domain.reward import Outcome, RewardModel
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import GEAR, NONE_THREAT, Action, Readings, ThreatId, combo_key


@dataclass(frozen=True)
class RobotSpec:
    threats: ThreatSpace
    believed: ObservationModel
    reward: RewardModel
    explainer: Explainer
    learning: str = "none"


@dataclass(frozen=True)
class Assessment:
    building: str
    readings: Mapping[str, str]
    belief: Mapping[ThreatId, float]
    impossible: bool
    decision: Decision
    threshold: Threshold
    explanations: Mapping[str, str]
    context: Mapping[str, Any]
    state_digest: str
    model: Mapping[str, Any] = field(default_factory=dict)

    @property
    def recommendation(self) -> Action:
        return self.decision.recommendation

    @property
    def values(self) -> Mapping[Action, float]:
        return self.decision.values


@dataclass(frozen=True)
class OutcomeReport:
    threat: ThreatId
    action: Action
    followed: bool
    robot_correct: bool
    participant_correct: bool
    outcome: Outcome
    texts: Mapping[str, str]


def robot_correct(recommendation: Action, threat: ThreatId) -> bool:
    """Right exactly when it recommended gear where a threat was present."""
    return (recommendation == GEAR) == (threat != NONE_THREAT)


class Robot:
    def __init__(self, spec: RobotSpec, state: Mapping[str, Any]) -> None:
        self.spec = spec
        self._state: dict[str, Any] = dict(state)
        self._rng = np.random.Generator(np.random.PCG64())
        self._rng.bit_generator.state = state["rng"]
        self._load_model()

    # -- state ---------------------------------------------------------------------------
    @classmethod
    def fresh(cls, spec: RobotSpec, seed: int) -> Robot:
        rng = np.random.Generator(np.random.PCG64(seed))
        state = {
            "believed": spec.believed.to_json(),
            "compliance": spec.reward.compliance,
            "steps": 0,
            "seed": seed,
            "rng": rng.bit_generator.state,
            "learning": {},
        }
        return cls(spec, state)

    @classmethod
    def restore(cls, spec: RobotSpec, state: Mapping[str, Any]) -> Robot:
        return cls(spec, state)

    def state(self) -> dict[str, Any]:
        out = dict(self._state)
        out["rng"] = self._rng.bit_generator.state
        return out

    def digest(self) -> str:
        return digest(self.state())

    @property
    def rng(self) -> np.random.Generator:
        return self._rng

    def _load_model(self) -> None:
        self.model = ObservationModel.from_json(
            self.spec.believed.sensors, self.spec.believed.threats, self._state["believed"]
        )
        self.reward = self.spec.reward.with_compliance(self._state["compliance"])
        self._policy_cache: tuple[PolicyMap, Node, Action | None, list[str]] | None = None
        self._reliability = sensor_reliability(self.model, self.spec.threats)

    # -- reasoning -----------------------------------------------------------------------
    def policy(self) -> tuple[PolicyMap, Node, Action | None, list[str]]:
        """The current policy over every reading combination, its tree and its rule text."""
        if self._policy_cache is None:
            prior = self.spec.threats.prior
            policy: dict[str, Action | None] = {}
            for combo in self.model.combinations():
                post = posterior(prior, self.model, combo)
                key = combo_key(combo, self.model.order)
                policy[key] = None if post.impossible else decide(self.reward, post.belief).recommendation
            tree = build_tree(policy, self.model.sensors)
            phrases = {s.id: {r: s.phrase(r) for r in s.readings} for s in self.model.sensors}
            action, clauses = describe(tree, self.model.sensors, phrases, policy)
            self._policy_cache = (policy, tree, action, clauses)
        return self._policy_cache

    def assess(self, readings: Readings, building: str, route_reason: str = "planned") -> Assessment:
        clean = self.model.validate_readings(readings)
        state_digest = self.digest()
        post = posterior(self.spec.threats.prior, self.model, clean)
        decision = decide(self.reward, post.belief)
        thr = threshold(self.reward, self.model.threats)
        _, _, p_action, p_clauses = self.policy()
        context = assessment_context(
            building=building,
            readings=clean,
            belief=post.belief,
            decision=decision,
            threshold=thr,
            model=self.model,
            threats=self.spec.threats,
            route_reason=route_reason,
            policy_action=p_action,
            policy_clauses=p_clauses,
            learning=self.spec.learning,
            reliability=self._reliability,
        )
        ids = tuple(t for t in self.spec.explainer.ids() if t not in OUTCOME_TEMPLATES)
        texts = self.spec.explainer.render_all(ids, context)
        return Assessment(
            building=building,
            readings=clean,
            belief=dict(post.belief),
            impossible=post.impossible,
            decision=decision,
            threshold=thr,
            explanations=texts,
            context=context,
            state_digest=state_digest,
            model={"believed": self._state["believed"], "compliance": self._state["compliance"]},
        )

    def report_outcome(self, assessment: Assessment, threat: ThreatId, action: Action) -> OutcomeReport:
        """What happened when the teammate entered; the after-outcome texts.

        Learning robots extend this to update their state; the base robot only reports.
        """
        outcome = self.spec.reward.outcome(action, threat)
        correct = robot_correct(assessment.recommendation, threat)
        context = dict(assessment.context)
        context["outcome"] = {
            "building": assessment.building,
            "threat": threat,
            "threat_label": self.spec.threats.label(threat),
            "injured": outcome.injured,
            "robot_correct": correct,
        }
        ids = tuple(t for t in self.spec.explainer.ids() if t in OUTCOME_TEMPLATES)
        texts = self.spec.explainer.render_all(ids, context)
        self._state["steps"] = int(self._state["steps"]) + 1
        return OutcomeReport(
            threat=threat,
            action=action,
            followed=action == assessment.recommendation,
            robot_correct=correct,
            participant_correct=(action == GEAR) == (threat != NONE_THREAT),
            outcome=outcome,
            texts=texts,
        )
