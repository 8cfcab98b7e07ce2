"""Model-free learning: a Q table over reading combinations, seeded from the prior POMDP.

Initialisation (seed §4.2): ``Q(ω, a) ← α_a · b(ω)`` with ``b(ω)`` the prior model's
posterior for the combination (the prior where the model deems ω impossible).  After a
building with readings ω and revealed threat t the robot moves the entry of its
recommendation a towards a target:

* reward source ``outcome``: the total reward of what the teammate actually did,
  ``r(action, t)`` — so a teammate who ignores the advice shapes Q, and two participants
  of one condition can meet different robots;
* reward source ``recommendation``: ``α_a(t) = c·r(a, t) + (1 − c)·r(ā, t)``, what the
  recommendation earns for the revealed threat under the robot's compliance model (with
  c = 1: the reward had it been followed) — the same whatever the participant does.

With ``counterfactual`` the untaken recommendation ā also moves, towards ``α_ā(t)``.
Values are rewards (completion included, as in ``α``); explanations speak of costs,
``cost = completion − Q`` (completion is the same for both actions).
"""

from __future__ import annotations

from collections.abc import Mapping

from trustscout.domain.belief import posterior
from trustscout.domain.learning.spec import ModelFreeSpec
from trustscout.domain.reward import RewardModel, dot
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import ACTIONS, Action, ThreatId, combo_key, other

QTable = dict[str, dict[str, float]]
Counts = dict[str, dict[str, int]]


def initial_q(model: ObservationModel, threats: ThreatSpace, reward: RewardModel) -> QTable:
    alpha = reward.alpha(model.threats)
    out: QTable = {}
    for combo in model.combinations():
        belief = posterior(threats.prior, model, combo).belief
        out[combo_key(combo, model.order)] = {a: dot(alpha[a], belief) for a in ACTIONS}
    return out


def step_size(spec: ModelFreeSpec, n: int) -> float:
    """η for the n-th update (n ≥ 1) of an entry."""
    if spec.learning_rate == "constant":
        return spec.rate
    return 1.0 / (spec.prior_weight + n)


def targets(
    spec: ModelFreeSpec,
    reward: RewardModel,
    recommendation: Action,
    action: Action,
    threat: ThreatId,
    threats: tuple[ThreatId, ...],
) -> dict[Action, float]:
    """The targets of this building, per recommendation entry to update."""
    alpha = reward.alpha(threats)
    out: dict[Action, float] = {}
    if spec.reward_source == "outcome":
        out[recommendation] = reward.outcome(action, threat).total
    else:
        out[recommendation] = alpha[recommendation][threat]
    if spec.counterfactual:
        out[other(recommendation)] = alpha[other(recommendation)][threat]
    return out


def update(
    spec: ModelFreeSpec, q: QTable, n: Counts, key: str, goals: Mapping[Action, float]
) -> tuple[dict[str, float], dict[str, int]]:
    """The new Q row and update counts of one combination."""
    row, counts = dict(q[key]), dict(n.get(key, {a: 0 for a in ACTIONS}))
    for a, target in goals.items():
        counts[a] = int(counts.get(a, 0)) + 1
        row[a] = row[a] + step_size(spec, counts[a]) * (target - row[a])
    return row, counts
