"""Model-based learning: the believed observation model follows the revealed threats.

Counts (default): each row ``O[s][t]`` starts as ``w`` pseudo-observations spread as the
initial model, ``c[s][t][r] = w·O₀[s][t][r]``; a building with threat t and reading r adds
1 to ``c[s][t][r]``; the model is ``c / Σ_r c``.  So after n observations of threat t the
row is ``(w·O₀ + n_r)/(w + n)``: at n = 0 exactly the prior model, and it tends to the
sensor's true frequencies.  Exponential: ``O ← (1 − η)·O + η·onehot(r)``.  Both keep every
row a probability distribution.

Compliance (optional, off by default): ``P(follow) = (w_c·c₀ + followed) / (w_c + n)``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from fractions import Fraction
from functools import lru_cache
from math import lcm
from typing import Any

from trustscout.domain.canonical import canonical_json
from trustscout.domain.learning.exact import fraction
from trustscout.domain.learning.spec import ModelBasedSpec
from trustscout.domain.types import Readings, ThreatId

Table = dict[str, dict[str, dict[str, float]]]


def initial_counts(model: Mapping[str, Mapping[str, Mapping[str, float]]], weight: float) -> Table:
    return {s: {t: {r: weight * p for r, p in row.items()} for t, row in tab.items()} for s, tab in model.items()}


def model_from_counts(counts: Mapping[str, Mapping[str, Mapping[str, float]]]) -> Table:
    out: Table = {}
    for s, tab in counts.items():
        out[s] = {}
        for t, row in tab.items():
            total = sum(row.values())
            out[s][t] = {r: (c / total if total > 0 else 1.0 / len(row)) for r, c in row.items()}
    return out


def update(
    spec: ModelBasedSpec,
    believed: Table,
    counts: Table | None,
    readings: Readings,
    threat: ThreatId,
) -> tuple[Table, Table | None]:
    """The new (believed model, counts) after seeing ``readings`` with ``threat`` inside."""
    if spec.update == "exponential":
        eta = spec.rate
        new = {s: {t: dict(row) for t, row in tab.items()} for s, tab in believed.items()}
        for s, reading in readings.items():
            row = new[s][threat]
            for r in row:
                row[r] = (1 - eta) * row[r] + (eta if r == reading else 0.0)
        return new, None
    assert counts is not None
    fresh = {s: {t: dict(row) for t, row in tab.items()} for s, tab in counts.items()}
    for s, reading in readings.items():
        fresh[s][threat][reading] += 1.0
    return model_from_counts(fresh), fresh


def compliance(state: Mapping[str, Any], initial: float, weight: float) -> float:
    followed, total = int(state.get("followed", 0)), int(state.get("total", 0))
    return (weight * initial + followed) / (weight + total) if weight + total > 0 else initial


ExactTable = dict[str, dict[str, dict[str, Fraction]]]


def exact_model(
    initial: Mapping[str, Mapping[str, Mapping[str, float]]],
    weight: float,
    observed: Mapping[str, Mapping[str, Mapping[str, int]]],
) -> ExactTable:
    """The counts model in exact rationals, for rounding the rates a participant reads.

    ``O[s][t][r] = (w·O₀[s][t][r] + n[s][t][r]) / (w + n[s][t])`` with ``w`` and ``O₀`` the
    decimals the config was written in (``0.03`` → 3/100, not its binary float) and ``n``
    the integer observations (``experience.sensor_counts``).  It equals ``model_from_counts``
    of the float counts up to float rounding, and is what the rounding rule must see.
    """
    scaled, scale = _scaled_prior(canonical_json(initial), weight)
    out: ExactTable = {}
    for s, tab in scaled.items():
        out[s] = {}
        for t, row in tab.items():
            seen = observed.get(s, {}).get(t, {})
            counts = {r: a + scale * int(seen.get(r, 0)) for r, a in row.items()}
            total = sum(counts.values())
            out[s][t] = {r: (Fraction(c, total) if total > 0 else Fraction(1, len(row))) for r, c in counts.items()}
    return out


@lru_cache(maxsize=256)
def _scaled_prior(initial_json: str, weight: float) -> tuple[dict[str, dict[str, dict[str, int]]], int]:
    """``w·O₀`` as integers over one common denominator (parsed once per model and weight)."""
    initial = json.loads(initial_json)
    w = fraction(weight)
    exact = {s: {t: {r: w * fraction(p) for r, p in row.items()} for t, row in tab.items()} for s, tab in initial.items()}
    scale = 1
    for tab in exact.values():
        for row in tab.values():
            for v in row.values():
                scale = lcm(scale, v.denominator)
    scaled = {s: {t: {r: int(v * scale) for r, v in row.items()} for t, row in tab.items()} for s, tab in exact.items()}
    return scaled, scale
