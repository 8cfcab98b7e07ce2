"""Factored reward: teammate health, time, mission completion.

For the action the teammate actually takes (``gear`` / ``no_gear``) and the true threat:

* health      = −w_h · injury_health        if entering without gear into danger, else 0
* time        = −w_m · (gear_minutes·[gear] + injury_minutes·[injured])
* completion  = completion                  (every searched building counts)

The robot's expected reward for a *recommendation* mixes in its model of the teammate:
with compliance ``c``, ``R(rec, t) = c·r(rec, t) + (1 − c)·r(other(rec), t)``.  Components
stay separate so an explanation can speak of "danger to you" and "slows you down" apart.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

from trustscout.domain.types import ACTIONS, GEAR, NONE_THREAT, Action, ThreatId, other

COMPONENTS: tuple[str, ...] = ("health", "time", "completion")


@dataclass(frozen=True)
class Outcome:
    """What happens when the teammate enters a building."""

    injured: bool
    minutes: float
    health_lost: float
    reward: Mapping[str, float]

    @property
    def total(self) -> float:
        return sum(self.reward.values())


@dataclass(frozen=True)
class RewardModel:
    gear_minutes: float
    injury_minutes: float
    injury_health: float
    minute_weight: float
    health_weight: float
    completion: float
    compliance: float

    def outcome(self, action: Action, threat: ThreatId) -> Outcome:
        injured = action != GEAR and threat != NONE_THREAT
        minutes = (self.gear_minutes if action == GEAR else 0.0) + (
            self.injury_minutes if injured else 0.0
        )
        health_lost = self.injury_health if injured else 0.0
        reward = {
            "health": -self.health_weight * health_lost,
            "time": -self.minute_weight * minutes,
            "completion": self.completion,
        }
        return Outcome(injured, minutes, health_lost, reward)

    def cost(self, action: Action, threat: ThreatId) -> float:
        """Cost (negated health + time reward, completion excluded) of an action taken."""
        r = self.outcome(action, threat).reward
        return -(r["health"] + r["time"])

    def component_alpha(
        self, recommendation: Action, threats: tuple[ThreatId, ...]
    ) -> dict[str, dict[ThreatId, float]]:
        """Per component, the alpha vector of a recommendation: ``α_a^k(t)``."""
        c = self.compliance
        out: dict[str, dict[ThreatId, float]] = {k: {} for k in COMPONENTS}
        for t in threats:
            followed = self.outcome(recommendation, t).reward
            ignored = self.outcome(other(recommendation), t).reward
            for k in COMPONENTS:
                out[k][t] = c * followed[k] + (1 - c) * ignored[k]
        return out

    def alpha(self, threats: tuple[ThreatId, ...]) -> dict[Action, dict[ThreatId, float]]:
        """One alpha vector per recommendation: ``V(b) = max_a α_a · b`` is piecewise linear."""
        return _alpha(self, threats)[0]

    def components_alpha(
        self, threats: tuple[ThreatId, ...]
    ) -> dict[Action, dict[str, dict[ThreatId, float]]]:
        """Per recommendation, the per-component alpha vectors (cached with ``alpha``)."""
        return _alpha(self, threats)[1]

    def with_compliance(self, compliance: float) -> RewardModel:
        return RewardModel(
            self.gear_minutes,
            self.injury_minutes,
            self.injury_health,
            self.minute_weight,
            self.health_weight,
            self.completion,
            compliance,
        )


@lru_cache(maxsize=64)
def _alpha(
    reward: RewardModel, threats: tuple[ThreatId, ...]
) -> tuple[dict[Action, dict[ThreatId, float]], dict[Action, dict[str, dict[ThreatId, float]]]]:
    comps = {a: reward.component_alpha(a, threats) for a in ACTIONS}
    vectors = {a: {t: sum(comps[a][k][t] for k in COMPONENTS) for t in threats} for a in ACTIONS}
    return vectors, comps


def dot(vector: Mapping[ThreatId, float], belief: Mapping[ThreatId, float]) -> float:
    return sum(vector[t] * belief[t] for t in vector)
