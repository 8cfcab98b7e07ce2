from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from tests.support.models import reward

from trustscout.domain.decision import decide, threshold
from trustscout.domain.reward import RewardModel

THREATS = ("none", "armed", "nbc")


def belief_with(p_threat: float, armed_share: float = 0.5) -> dict[str, float]:
    return {
        "none": 1 - p_threat,
        "armed": p_threat * armed_share,
        "nbc": p_threat * (1 - armed_share),
    }


costs = st.integers(1, 20)


@given(costs, costs, costs, st.floats(0.51, 1.0))
def test_threshold_is_gear_cost_over_injury_cost(gear, injury_minutes, health, compliance):
    # With compliance above one half the robot recommends gear exactly when
    # P(threat) * injury cost >= gear cost (algebra: Δ = (2c − 1)(P·L − G)).
    r = reward(compliance, gear, injury_minutes, health)
    expected = Fraction(gear, injury_minutes + health)
    thr = threshold(r, THREATS)
    if expected > 1:
        assert thr.p is None and thr.always == "no_gear"
    else:
        assert thr.p == pytest.approx(float(expected), abs=1e-12)
        assert thr.gear_at_or_above


@given(costs, costs, costs, st.floats(0.51, 1.0), st.floats(0, 1), st.floats(0, 1))
def test_recommendation_follows_the_threshold(gear, injury_minutes, health, compliance, p, share):
    r = reward(compliance, gear, injury_minutes, health)
    t = gear / (injury_minutes + health)
    assume(abs(p - t) > 1e-6)
    assert decide(r, belief_with(p, share)).recommendation == ("gear" if p > t else "no_gear")


@given(st.floats(0.0, 0.49), st.floats(0, 1))
def test_a_teammate_who_mostly_ignores_advice_inverts_the_policy(compliance, p):
    # Δ = (2c − 1)(P·L − G): below c = 1/2 recommending gear makes gear *less* likely.
    r = reward(compliance)
    thr = threshold(r, THREATS)
    assert thr.p == pytest.approx(0.5) and not thr.gear_at_or_above
    assume(abs(p - 0.5) > 1e-6)
    assert decide(r, belief_with(p)).recommendation == ("no_gear" if p > 0.5 else "gear")


@given(st.floats(0, 1))
def test_with_compliance_one_half_every_belief_is_a_tie_and_ties_give_gear(p):
    d = decide(reward(0.5), belief_with(p))
    assert d.tie and d.recommendation == "gear"
    assert threshold(reward(0.5), THREATS).always == "gear"


def test_an_exact_tie_gives_gear():
    # Gear 3, injury 4 + 2 = 6: P(threat) = 1/2 is exactly on the threshold.
    d = decide(reward(1.0), belief_with(0.5))
    assert d.values["gear"] == d.values["no_gear"]
    assert d.tie and d.recommendation == "gear"


def test_factored_components_are_kept_apart():
    r = RewardModel(3, 4, 2, 1, 1, 1, 1.0)
    d = decide(r, belief_with(0.25))
    # no gear: expected health −2·0.25, time −4·0.25; gear: time −3, health 0; completion 1 both.
    assert d.components["no_gear"]["health"] == pytest.approx(-0.5)
    assert d.components["no_gear"]["time"] == pytest.approx(-1.0)
    assert d.components["gear"]["health"] == 0
    assert d.components["gear"]["time"] == pytest.approx(-3.0)
    assert d.components["gear"]["completion"] == d.components["no_gear"]["completion"] == 1


def test_changing_rewards_moves_the_threshold():
    cheap_gear = threshold(reward(1.0, gear=1), THREATS).p
    dear_gear = threshold(reward(1.0, gear=5), THREATS).p
    assert cheap_gear == pytest.approx(1 / 6) and dear_gear == pytest.approx(5 / 6)


@given(
    st.fixed_dictionaries(
        {"none": st.integers(1, 50), "armed": st.integers(1, 50), "nbc": st.integers(1, 50)}
    ),
    st.sampled_from(["true", "false"]),
    st.sampled_from(["nobody", "friendly", "suspicious"]),
    st.sampled_from(["true", "false"]),
)
def test_changing_the_prior_moves_the_decision_as_the_odds_say(weights, cam, mic, nbc):
    # Gear iff posterior odds of a threat ≥ t / (1 − t), with t = G / L = 1/2 here:
    # Σ_threat prior(t)·L(t) ≥ prior(none)·L(none), computed exactly.
    from tests.support.models import TABLES_2016, model_2016

    from trustscout.domain.belief import posterior

    total = sum(weights.values())
    prior = {t: w / total for t, w in weights.items()}
    obs = {"camera": cam, "microphone": mic, "nbc": nbc}

    def lik(t: str) -> Fraction:
        out = Fraction(1)
        for s, r in obs.items():
            out *= Fraction(TABLES_2016[s][t][r])
        return out

    danger = sum(Fraction(prior[t]) * lik(t) for t in ("armed", "nbc"))
    safe = Fraction(prior["none"]) * lik("none")
    assume(abs(danger - safe) > Fraction(1, 10**6) * (danger + safe))  # away from a float tie
    got = decide(reward(1.0), posterior(prior, model_2016(), obs).belief).recommendation
    assert got == ("gear" if danger > safe else "no_gear")


def test_when_gear_costs_as_much_as_an_injury_the_threshold_is_certainty():
    # gear 6 = injury 4 + 2: gear only when a threat is certain (P = 1, a tie → gear).
    thr = threshold(reward(1.0, gear=6), THREATS)
    assert thr.p == 1.0 and thr.gear_at_or_above
    assert decide(reward(1.0, gear=6), belief_with(1.0)).recommendation == "gear"
    assert decide(reward(1.0, gear=6), belief_with(0.99)).recommendation == "no_gear"
