"""Exact Bayesian belief over one building's threat.

``b(t) ∝ prior(t) · Π_s O[s][t][r_s]`` — readings are conditionally independent given
the threat, so the posterior is one product per threat and one normalisation.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from trustscout.domain.sensors import ObservationModel
from trustscout.domain.types import NONE_THREAT, Readings, ThreatId


@dataclass(frozen=True)
class Posterior:
    belief: Mapping[ThreatId, float]
    #: P(readings) under the model; 0 means the model deems the combination impossible.
    evidence: float

    @property
    def impossible(self) -> bool:
        return self.evidence == 0.0

    @property
    def p_threat(self) -> float:
        """P(some threat) = 1 − P(none), the quantity the policy thresholds."""
        return 1.0 - self.belief[NONE_THREAT]


def posterior(
    prior: Mapping[ThreatId, float], model: ObservationModel, readings: Readings
) -> Posterior:
    """The posterior; a combination the model deems impossible keeps the prior (marked)."""
    joint = {t: prior[t] * model.likelihood(readings, t) for t in model.threats}
    evidence = sum(joint.values())
    if evidence == 0.0:
        return Posterior(dict(prior), 0.0)
    return Posterior({t: v / evidence for t, v in joint.items()}, evidence)
