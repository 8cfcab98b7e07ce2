"""One learning step over the robot's JSON-able state, for every learning mode.

The state's ``learning`` section holds ``experience`` (always, for a learning robot),
``counts`` (model-based counts), ``q`` and ``n`` (model-free) and ``compliance_seen``
(compliance learning).  ``apply`` mutates that section and the ``believed`` /
``compliance`` entries and returns what changed as a ``LearningUpdate``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, cast

from trustscout.domain.decision import choose
from trustscout.domain.learning import experience, model_based, model_free
from trustscout.domain.learning.spec import MODEL_BASED, MODEL_FREE, LearningSpec
from trustscout.domain.reward import RewardModel
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import Action, Readings, ThreatId


@dataclass(frozen=True)
class LearningUpdate:
    """What one building taught the robot (stored as the encounter's learning_update)."""

    mode: str
    key: str
    threat: ThreatId
    followed: bool
    #: Model-based: the believed tables before and after (sensor → threat → reading → p).
    believed_before: Mapping[str, Any] | None = None
    believed_after: Mapping[str, Any] | None = None
    #: Model-free: the Q row before and after, and the targets it moved towards.
    q_before: Mapping[str, float] | None = None
    q_after: Mapping[str, float] | None = None
    targets: Mapping[str, float] = field(default_factory=dict)
    compliance_before: float | None = None
    compliance_after: float | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "mode": self.mode,
            "key": self.key,
            "threat": self.threat,
            "followed": self.followed,
            "believed_before": self.believed_before,
            "believed_after": self.believed_after,
            "q_before": dict(self.q_before) if self.q_before is not None else None,
            "q_after": dict(self.q_after) if self.q_after is not None else None,
            "targets": dict(self.targets),
            "compliance_before": self.compliance_before,
            "compliance_after": self.compliance_after,
        }


def initial_state(spec: LearningSpec, believed: ObservationModel, threats: ThreatSpace, reward: RewardModel) -> dict[str, Any]:
    if not spec.learns:
        return {}
    out: dict[str, Any] = {"experience": experience.empty()}
    if spec.mode == MODEL_BASED and spec.model_based.update == "counts":
        out["counts"] = model_based.initial_counts(believed.to_json(), spec.model_based.prior_weight)
    if spec.mode == MODEL_FREE:
        out["q"] = model_free.initial_q(believed, threats, reward)
        out["n"] = {}
    if spec.learn_compliance:
        out["compliance_seen"] = {"followed": 0, "total": 0}
    return out


def apply(
    spec: LearningSpec,
    state: dict[str, Any],
    *,
    key: str,
    readings: Readings,
    threat: ThreatId,
    recommendation: Action,
    action: Action,
    reward: RewardModel,
    initial_compliance: float,
    threats: tuple[ThreatId, ...],
) -> LearningUpdate:
    """Learn from one building whose threat is now revealed (mutates ``state``)."""
    learning = state["learning"]
    experience.record(learning["experience"], key, threat)
    followed = action == recommendation
    c_before = c_after = None
    if spec.learn_compliance:
        seen = learning["compliance_seen"]
        seen["total"] = int(seen["total"]) + 1
        seen["followed"] = int(seen["followed"]) + (1 if followed else 0)
        c_before = float(state["compliance"])
        c_after = model_based.compliance(seen, initial_compliance, spec.compliance_prior_weight)
        state["compliance"] = c_after
    if spec.mode == MODEL_BASED:
        before = state["believed"]
        after, counts = model_based.update(spec.model_based, before, learning.get("counts"), readings, threat)
        state["believed"] = after
        if counts is not None:
            learning["counts"] = counts
        return LearningUpdate(spec.mode, key, threat, followed, before, after,
                              compliance_before=c_before, compliance_after=c_after)
    if spec.mode == MODEL_FREE:
        goals = model_free.targets(spec.model_free, reward, recommendation, action, threat, threats)
        q_before = dict(learning["q"][key])
        row, counts_row = model_free.update(spec.model_free, learning["q"], learning["n"], key, goals)
        learning["q"][key] = row
        learning["n"][key] = counts_row
        return LearningUpdate(spec.mode, key, threat, followed, q_before=q_before, q_after=row,
                              targets={str(a): v for a, v in goals.items()}, compliance_before=c_before, compliance_after=c_after)
    raise ValueError(f"robot with learning {spec.mode!r} does not learn")


def q_policy(q: Mapping[str, Mapping[str, float]]) -> dict[str, Action | None]:
    """The learned policy: argmax Q per combination, with the decision's tie rule."""
    return {k: choose(cast(Mapping[Action, float], row))[0] for k, row in q.items()}
