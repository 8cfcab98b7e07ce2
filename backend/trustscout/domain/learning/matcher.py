"""Policy matching for a robot: its condition's grid, its current policy, the chosen model.

The grid is built around the robot's *initial* believed model, prior and rewards, so the
code table is shared by every robot of a condition (and cached per process).  The
``most_likely`` rule scores a candidate by the log-likelihood of the experience data,
``Σ_s Σ_t Σ_r n[s][t][r]·log O_cand[s][t][r]``, which separates by grid parameter; the
``calibrated`` rule (default) first tries the initial model and the experience model
(``choice.py``).  ``Matched.prior`` is the threat prior the texts read with the model.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Any

from trustscout.domain.canonical import canonical_json
from trustscout.domain.decision import choose
from trustscout.domain.explanation.context import sensor_reliability
from trustscout.domain.learning.choice import PSEUDO, WEIGHTS, parameter_scores, pseudo_counts
from trustscout.domain.learning.grid import MatchingProblem, default_parameters, problem_for
from trustscout.domain.learning.policy_matching import (
    CALIBRATED,
    CLOSEST_TO_PRIOR,
    MOST_LIKELY,
    CodeTable,
    Matches,
    code_table,
)
from trustscout.domain.reward import RewardModel, dot
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.types import ACTIONS, GEAR, Action, combo_key


@dataclass(frozen=True)
class Matched:
    matches: Matches
    model: ObservationModel
    reliability: list[dict[str, Any]]
    #: The threat prior the S and P texts read with ``model`` (the robot's, but for the
    #: experience model, whose prior is estimated too).
    prior: Mapping[str, float] = field(default_factory=dict)
    #: ``initial`` | ``experience`` | ``grid``: which step of the choice gave ``model``.
    source: str = "grid"
    #: ``experience``: the weight, in buildings, the initial model needed (``choice.WEIGHTS``).
    weight: float | None = None


@dataclass
class _PerSpec:
    spec: Any
    problem: MatchingProblem
    combos: tuple[tuple[tuple[str, str], ...], ...]
    table: CodeTable | None = None
    #: Chosen parameter values → (candidate model, its reliability), built once each.
    models: dict[tuple[Fraction, ...], tuple[ObservationModel, list[dict[str, Any]]]] = field(default_factory=dict)
    #: The policy of the initial model (= the initial Q policy) and its reliability.
    start_policy: dict[str, Action | None] | None = None
    start_reliability: list[dict[str, Any]] | None = None
    #: (policy, experience) → the choice made, for the robot restored twice per building.
    chosen: dict[str, Matched] = field(default_factory=dict)


_PROBLEMS: dict[int, _PerSpec] = {}


def _per_spec(spec: Any) -> _PerSpec:
    hit = _PROBLEMS.get(id(spec))
    if hit is None or hit.spec is not spec:
        params = spec.learning_spec.matching.parameters or default_parameters(spec.believed.sensors)
        problem = problem_for(spec.believed, spec.threats, spec.reward, params)
        combos = tuple(tuple(c.items()) for c in spec.believed.combinations())
        if len(_PROBLEMS) > 1024:
            _PROBLEMS.clear()
        hit = _PerSpec(spec, problem, combos)
        _PROBLEMS[id(spec)] = hit
    return hit


def problem_of(spec: Any) -> tuple[MatchingProblem, tuple[tuple[tuple[str, str], ...], ...]]:
    """The matching problem of a ``RobotSpec`` (memoised per spec object)."""
    hit = _per_spec(spec)
    return hit.problem, hit.combos


def target_code(keys: tuple[str, ...], policy: Mapping[str, Action | None]) -> int:
    return sum(1 << k for k, key in enumerate(keys) if policy.get(key) == GEAR)


def match_policy(spec: Any, policy: Mapping[str, Action | None], learning: Mapping[str, Any],
                 reward: RewardModel | None = None, key: str | None = None) -> Matched:
    """The model the robot's texts read (``choice.py``); ``key``: the combination it is
    looking at, which the experience model must advise on as the robot does."""
    per = _per_spec(spec)
    if per.table is None:
        per.table = code_table(per.problem, per.combos)
    table, problem = per.table, per.problem
    rule = spec.learning_spec.matching.choose
    data = learning.get("experience")
    memo = canonical_json([rule, dict(policy), data, None if reward is None else reward.compliance, key])
    hit = per.chosen.get(memo)
    if hit is not None:
        return hit
    target = target_code(table.combos, policy)
    result = None
    if rule == CALIBRATED:
        result = _initial_or_experience(spec, per, policy, data, reward or spec.reward, table.query(target), key)
    if result is None:
        scores = parameter_scores(problem, data) if rule in (MOST_LIKELY, CALIBRATED) else None
        m = table.query(target, MOST_LIKELY if rule == CALIBRATED else rule, scores)
        model, reliability = _grid_model(spec, per, m.chosen)
        result = Matched(m, model, reliability, dict(spec.threats.prior), "grid")
    if len(per.chosen) > 256:
        per.chosen.clear()
    per.chosen[memo] = result
    return result


def _grid_model(spec: Any, per: _PerSpec, values: tuple[Fraction, ...]) -> tuple[ObservationModel, list[dict[str, Any]]]:
    hit = per.models.get(values)
    if hit is None:
        model = per.problem.model(values, spec.believed.sensors)
        hit = (model, sensor_reliability(model, spec.threats))
        per.models[values] = hit
    return hit


def _initial_or_experience(spec: Any, per: _PerSpec, policy: Mapping[str, Action | None],
                           data: Mapping[str, Any] | None, reward: RewardModel, m: Matches,
                           key: str | None) -> Matched | None:
    """Steps 1 and 2 of the ``calibrated`` rule (``choice.py``), or None for step 3.

    The experience model must advise as the robot does on every combination the robot has
    met and on ``key``; elsewhere the learned policy is still its initial guess (a
    combination never met keeps its initial Q), which the counts say nothing about.
    """
    if per.start_policy is None:
        per.start_policy = model_policy(spec.believed, spec.threats.prior, spec.reward)
        per.start_reliability = sensor_reliability(spec.believed, spec.threats)
    if _same(policy, per.start_policy):
        assert per.start_reliability is not None
        chosen = replace(m, rule=CLOSEST_TO_PRIOR, chosen=per.problem.prior_values())
        return Matched(chosen, spec.believed, per.start_reliability, dict(spec.threats.prior), "initial")
    met = set((data or {}).get("visits", {})) | ({key} if key is not None else set())
    learned = {k: a for k, a in policy.items() if k in met}
    for weight in WEIGHTS:
        model, prior = experience_model(spec, per.problem, data, weight)
        if _same(learned, model_policy(model, prior, reward)):
            chosen = replace(m, rule=MOST_LIKELY, chosen=rates_of(per.problem, model))
            return Matched(chosen, model, sensor_reliability(model, spec.threats), prior, "experience", weight)
    return None


def _same(learned: Mapping[str, Action | None], other: Mapping[str, Action | None]) -> bool:
    """Equal on every combination both deem possible."""
    return all(a is None or other.get(k) is None or other[k] == a for k, a in learned.items())


def model_policy(model: ObservationModel, prior: Mapping[str, float], reward: RewardModel) -> dict[str, Action | None]:
    """The optimal policy of (prior, model): ``decide``'s argmax and tie rule, without the
    per-component values the texts need (this runs for every candidate weight)."""
    alpha = reward.alpha(model.threats)
    out: dict[str, Action | None] = {}
    for combo in model.combinations():
        joint = {t: prior[t] * model.likelihood(combo, t) for t in model.threats}
        evidence = sum(joint.values())
        key = combo_key(combo, model.order)
        if evidence == 0.0:
            out[key] = None
            continue
        belief = {t: v / evidence for t, v in joint.items()}
        out[key] = choose({a: dot(alpha[a], belief) for a in ACTIONS})[0]
    return out


def experience_model(spec: Any, problem: MatchingProblem, data: Mapping[str, Any] | None,
                     weight: float = PSEUDO) -> tuple[ObservationModel, dict[str, float]]:
    """The POMDP most likely given the counts, the initial one worth ``weight`` buildings."""
    counts = pseudo_counts(problem, data, weight)
    tables = {s: {t: {r: n / sum(row.values()) for r, n in row.items()} for t, row in by_t.items()}
              for s, by_t in counts.items()}
    found: dict[str, float] = {t: 0.0 for t in problem.threats}
    for row in (data or {}).get("threats", {}).values():
        for t, n in row.items():
            found[t] = found.get(t, 0.0) + float(n)
    total = sum(found.values())
    prior = {t: (weight * float(spec.threats.prior[t]) + found[t]) / (weight + total) for t in problem.threats}
    return ObservationModel(spec.believed.sensors, spec.believed.threats, tables), prior


def rates_of(problem: MatchingProblem, model: ObservationModel) -> tuple[Fraction, ...]:
    """Each grid parameter's value in ``model`` (the mean over the rows it governs)."""
    out = []
    for p in problem.parameters:
        s = next(x for x in problem.sensors if x.id == p.sensor)
        rows = [t for t in problem.threats if (t in s.detects) == (p.rate == "detect")]
        rates = [sum(model.tables[s.id][t][r] for r in s.positive) for t in rows]
        out.append(Fraction(sum(rates) / len(rates)) if rates else Fraction(0))
    return tuple(out)
