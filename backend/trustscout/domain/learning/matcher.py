"""Policy matching for a robot: its condition's grid, its current policy, the chosen model.

The grid is built around the robot's *initial* believed model, prior and rewards, so the
code table is shared by every robot of a condition (and cached per process).  The
``most_likely`` rule scores a candidate by the log-likelihood of the experience data,
``Σ_s Σ_t Σ_r n[s][t][r]·log O_cand[s][t][r]``, which separates by grid parameter.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from trustscout.domain.explanation.context import sensor_reliability
from trustscout.domain.learning import experience
from trustscout.domain.learning.grid import MatchingProblem, default_parameters, problem_for
from trustscout.domain.learning.policy_matching import MOST_LIKELY, CodeTable, Matches, code_table
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.types import GEAR, Action


@dataclass(frozen=True)
class Matched:
    matches: Matches
    model: ObservationModel
    reliability: list[dict[str, Any]]


@dataclass
class _PerSpec:
    spec: Any
    problem: MatchingProblem
    combos: tuple[tuple[tuple[str, str], ...], ...]
    table: CodeTable | None = None
    #: Chosen parameter values → (candidate model, its reliability), built once each.
    models: dict[tuple[Fraction, ...], tuple[ObservationModel, list[dict[str, Any]]]] = field(default_factory=dict)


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


def likelihood_scores(problem: MatchingProblem, data: Mapping[str, Any] | None) -> list[list[float]]:
    counts = experience.sensor_counts(data) if data else {}
    out = []
    for i, p in enumerate(problem.parameters):
        s = next(x for x in problem.sensors if x.id == p.sensor)
        rows = [t for t in problem.threats if problem.governing(s, t) == i]
        scores = []
        for v in p.values:
            total = 0.0
            for t in rows:
                row = problem.row(s, t, v)
                for r, n in counts.get(s.id, {}).get(t, {}).items():
                    if n:
                        total += n * math.log(row[r]) if row[r] > 0 else -math.inf
            scores.append(total)
        out.append(scores)
    return out


def match_policy(spec: Any, policy: Mapping[str, Action | None], learning: Mapping[str, Any]) -> Matched:
    per = _per_spec(spec)
    if per.table is None:
        per.table = code_table(per.problem, per.combos)
    table, problem = per.table, per.problem
    rule = spec.learning_spec.matching.choose
    scores = likelihood_scores(problem, learning.get("experience")) if rule == MOST_LIKELY else None
    m = table.query(target_code(table.combos, policy), rule, scores)
    hit = per.models.get(m.chosen)
    if hit is None:
        model = problem.model(m.chosen, spec.believed.sensors)
        hit = (model, sensor_reliability(model, spec.threats))
        per.models[m.chosen] = hit
    return Matched(m, hit[0], hit[1])
