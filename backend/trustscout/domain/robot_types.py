"""The robot's values: the spec it is built from and what it answers with.

``RobotSpec`` is everything fixed by the study config and condition; ``Assessment`` is
what the robot says of one building, ``OutcomeReport`` what it says once the threat is
revealed, ``Texts`` their explanation texts, rendered only when read.  ``robot.Robot``
builds them; the study, the services and the tests read them.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from trustscout.domain.decision import Decision, Threshold
from trustscout.domain.explanation.render import Explainer
from trustscout.domain.learning.learner import LearningUpdate
from trustscout.domain.learning.spec import NONE, LearningSpec
from trustscout.domain.reward import Outcome, RewardModel
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import GEAR, NONE_THREAT, Action, ThreatId


@dataclass(frozen=True)
class RobotSpec:
    threats: ThreatSpace
    believed: ObservationModel
    reward: RewardModel
    explainer: Explainer
    #: A ``LearningSpec``, or just a mode name (``"none"`` = the 2016 robot).
    learning: LearningSpec | str = NONE

    @property
    def learning_spec(self) -> LearningSpec:
        return self.learning if isinstance(self.learning, LearningSpec) else LearningSpec(self.learning)

    @property
    def mode(self) -> str:
        return self.learning_spec.mode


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
    #: What the building taught a learning robot (None for learning ``none``).
    update: LearningUpdate | None = None


class Texts(Mapping[str, str]):
    """Explanation texts rendered on first access (then kept): a participant sees a few of
    the twenty or so templates, so rendering all of them every building is wasted work.
    ``dict(texts)`` renders them all; a template that fails raises ``TemplateProblem``."""

    def __init__(self, explainer: Explainer, ids: tuple[str, ...], context: Mapping[str, Any]) -> None:
        self._explainer, self._ids, self._context = explainer, ids, context
        self._shared: dict[str, Any] | None = None
        self._done: dict[str, str] = {}

    def __getitem__(self, key: str) -> str:
        hit = self._done.get(key)
        if hit is None:
            if key not in self._ids:
                raise KeyError(key)
            if self._shared is None:
                self._shared = self._explainer.prepare(self._context)
            hit = self._explainer.render_prepared(key, self._shared)
            self._done[key] = hit
        return hit

    def __iter__(self) -> Iterator[str]:
        return iter(self._ids)

    def __len__(self) -> int:
        return len(self._ids)

    def __contains__(self, key: object) -> bool:
        return key in self._ids

    def __repr__(self) -> str:
        return f"Texts({dict(self)!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Mapping) and dict(self) == dict(other)

    __hash__ = None  # type: ignore[assignment]


def robot_correct(recommendation: Action, threat: ThreatId) -> bool:
    """Right exactly when it recommended gear where a threat was present."""
    return (recommendation == GEAR) == (threat != NONE_THREAT)
