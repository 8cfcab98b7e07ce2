"""What a condition fixes about how its robot learns (built from config by the study layer)."""

from __future__ import annotations

from dataclasses import dataclass, field

from trustscout.domain.learning.grid import GridParameter
from trustscout.domain.learning.policy_matching import CALIBRATED
from trustscout.domain.sensors import ObservationModel

NONE = "none"
MODEL_BASED = "model_based"
MODEL_FREE = "model_free"
MODES = (NONE, MODEL_BASED, MODEL_FREE)


@dataclass(frozen=True)
class ModelBasedSpec:
    """Update of the believed O once the threat is revealed.

    ``counts``: ``O[s][t][r] = (w·O₀[s][t][r] + n[s][t][r]) / (w + n[s][t])`` — the initial
    model is worth ``prior_weight`` = w observations per threat row.  ``exponential``:
    ``O[s][t] ← (1 − η)·O[s][t] + η·onehot(r)`` with ``rate`` = η (as in the original code).
    """

    update: str = "counts"  # "counts" | "exponential"
    prior_weight: float = 10.0
    rate: float = 0.1


@dataclass(frozen=True)
class ModelFreeSpec:
    """``Q(ω, a) ← Q(ω, a) + η·(target − Q(ω, a))`` after each building.

    ``learning_rate`` ``constant`` uses η = ``rate``; ``inverse_count`` uses
    ``η = 1 / (n₀ + n)`` after the n-th update of that entry, so Q is the running mean of
    the targets with the initial value worth ``prior_weight`` = n₀ targets.
    ``reward_source``: ``outcome`` = the total reward of what the teammate did;
    ``recommendation`` = ``α_a(t)`` for the revealed threat, independent of the teammate.
    ``counterfactual`` also moves the untaken recommendation towards ``α_other(t)``.
    ``exploration`` is the ε of ε-greedy advice (0: never deliberately bad advice).
    """

    learning_rate: str = "inverse_count"  # "constant" | "inverse_count"
    rate: float = 0.1
    prior_weight: float = 5.0
    reward_source: str = "recommendation"  # "outcome" | "recommendation"
    counterfactual: bool = True
    exploration: float = 0.0


@dataclass(frozen=True)
class MatchingSpec:
    parameters: tuple[GridParameter, ...] = ()  # empty: every sensor's two rates on tenths
    choose: str = CALIBRATED


@dataclass(frozen=True)
class LearningSpec:
    mode: str = NONE
    model_based: ModelBasedSpec = field(default_factory=ModelBasedSpec)
    model_free: ModelFreeSpec = field(default_factory=ModelFreeSpec)
    matching: MatchingSpec = field(default_factory=MatchingSpec)
    #: Learn P(teammate follows) from what the teammate does (off: seed §4.1).
    learn_compliance: bool = False
    compliance_prior_weight: float = 10.0
    #: Simulated buildings before the first mission, drawn on the robot's own stream.
    pre_experience: int = 0
    #: The model pre-experience is drawn from (the condition's true model).
    world_model: ObservationModel | None = None

    @property
    def learns(self) -> bool:
        return self.mode != NONE
