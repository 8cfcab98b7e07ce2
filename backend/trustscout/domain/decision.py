"""The recommendation: argmax over alpha vectors, with an explicit tie rule.

``Δ(b) = (α_gear − α_no_gear) · b``.  Tie rule: when ``|Δ| ≤ TIE_TOLERANCE · scale``
(scale = the larger magnitude of the two values, at least 1) the robot recommends
**gear** — on a knife edge it errs on the side of the teammate's safety.  The tolerance
absorbs float noise in beliefs that are exactly on the threshold in real arithmetic.

Because gear costs the same whatever is inside, Δ depends on the belief only through
P(threat) = 1 − P(none) whenever every dangerous threat costs the same, so the policy is a
single threshold on P(threat).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

from trustscout.domain.reward import COMPONENTS, RewardModel, dot
from trustscout.domain.types import ACTIONS, GEAR, NO_GEAR, NONE_THREAT, Action, ThreatId

TIE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Decision:
    values: Mapping[Action, float]
    components: Mapping[Action, Mapping[str, float]]
    recommendation: Action
    tie: bool


def choose(values: Mapping[Action, float]) -> tuple[Action, bool]:
    """Argmax with the tie rule (gear on a tie)."""
    delta = values[GEAR] - values[NO_GEAR]
    scale = max(1.0, abs(values[GEAR]), abs(values[NO_GEAR]))
    if abs(delta) <= TIE_TOLERANCE * scale:
        return GEAR, True
    return (GEAR if delta > 0 else NO_GEAR), False


def decide(reward: RewardModel, belief: Mapping[ThreatId, float]) -> Decision:
    threats = tuple(belief)
    alpha = reward.alpha(threats)
    values = {a: dot(alpha[a], belief) for a in ACTIONS}
    comps = reward.components_alpha(threats)
    components = {a: {k: dot(v, belief) for k, v in comps[a].items()} for a in ACTIONS}
    recommendation, tie = choose(values)
    return Decision(values, components, recommendation, tie)


@dataclass(frozen=True)
class Threshold:
    """The P(threat) at which the best recommendation switches.

    ``gear_at_or_above`` is True in the usual case (compliance > 0.5): gear is
    recommended when P(threat) ≥ ``p``.  ``p`` is None when one recommendation wins
    everywhere (``always`` says which).
    """

    p: float | None
    gear_at_or_above: bool
    always: Action | None = None


@lru_cache(maxsize=64)
def threshold(reward: RewardModel, threats: tuple[ThreatId, ...]) -> Threshold:
    """Solve ``Δ = 0`` along P(threat): ``Δ = δ_none + P(threat)·(δ_threat − δ_none)``."""
    alpha = reward.alpha(threats)
    delta = {t: alpha[GEAR][t] - alpha[NO_GEAR][t] for t in threats}
    dangerous = [t for t in threats if t != NONE_THREAT]
    d_threat = sum(delta[t] for t in dangerous) / len(dangerous)
    d_none = delta[NONE_THREAT]
    slope = d_threat - d_none
    if abs(slope) <= TIE_TOLERANCE * max(1.0, abs(d_threat), abs(d_none)):
        # Δ constant: compliance 0.5 or no cost difference; the tie rule or the sign decides.
        always = GEAR if d_none >= -TIE_TOLERANCE * max(1.0, abs(d_none)) else NO_GEAR
        return Threshold(None, True, always)
    p = -d_none / slope
    gear_above = slope > 0
    # Snap float noise at the ends: gear cost == injury cost switches exactly at P = 1.
    for end in (0.0, 1.0):
        if abs(p - end) <= TIE_TOLERANCE:
            p = end
    if 0.0 < p <= 1.0:
        return Threshold(p, gear_above)
    # The switch point lies outside (0, 1]: one recommendation wins on every belief.
    if gear_above:
        return Threshold(None, True, GEAR if p <= 0.0 else NO_GEAR)
    return Threshold(None, False, NO_GEAR if p <= 0.0 else GEAR)


def expected_components(decision: Decision, action: Action) -> Mapping[str, float]:
    return {k: decision.components[action][k] for k in COMPONENTS}
