"""Every number a participant reads equals the model's own number after the shared rule."""

from __future__ import annotations

import re
from fractions import Fraction
from itertools import product

import pytest
from hypothesis import given, settings
from tests.support.models import SENSORS, THREATS, frac_percent, models, priors, spec
from tests.support.texts import CHANCE, says_chance

from trustscout.domain.robot import Robot

COMBOS = [
    dict(zip([s.id for s in SENSORS], c, strict=True))
    for c in product(*(s.readings for s in SENSORS))
]


def numbers(text: str) -> list[int]:
    return [int(n) for n in re.findall(r"(\d+)%", text)]


def exact_posterior(prior, model, obs):
    joint = {t: Fraction(prior[t]) for t in THREATS}
    for t in THREATS:
        for s in SENSORS:
            joint[t] *= Fraction(model.tables[s.id][t][obs[s.id]])
    z = sum(joint.values())
    return {t: float(v / z) for t, v in joint.items()}


@pytest.mark.parametrize("obs", COMBOS, ids=lambda c: ",".join(c.values()))
def test_confidence_and_outcome_likelihood_state_the_belief(obs):
    robot = Robot.fresh(spec(), 0)
    a = robot.assess(obs, "Library")
    b = exact_posterior(robot.spec.threats.prior, robot.model, obs)
    safe = a.recommendation == "no_gear"
    # A chance that rounds to 100% or 0% without being certain is said "more than 99%" /
    # "less than 1%" (all three sensors positive: P(none) is about 1e-4).
    conf = re.search(r"I am " + CHANCE + " confident", a.explanations["S"])
    p = re.search(r"there is an? " + CHANCE + " chance", a.explanations["P"])
    assert conf and says_chance(conf[1], Fraction(b["none"] if safe else 1 - b["none"]))
    assert p and says_chance(p[1], Fraction(1 - b["none"]))
    assert ("safe" in a.explanations["S"]) == safe


@settings(deadline=None)
@given(priors(), models(detecting=False))
def test_sensor_reliability_states_the_believed_model(prior, model):
    robot = Robot.fresh(spec(model, prior), 0)
    text = robot.assess(COMBOS[0], "Library").explanations["O"]
    expected = []
    for s in SENSORS:
        det = s.detects[0]
        # A static robot's model is the decimals it was configured with (the shortest
        # decimal of each float, as the YAML wrote it); a miss pools every negative reading,
        # summed exactly, so a rate on a half-percent boundary rounds up (0.025 → 3%).
        miss = sum(Fraction(repr(model.tables[s.id][det][r])) for r in s.negative)
        fa = sum(Fraction(repr(model.tables[s.id]["none"][r])) for r in s.positive)
        expected += [frac_percent(miss), frac_percent(fa)]
        # Rows of the other threats the sensor does not detect are stated where they differ.
        for t in THREATS:
            if t not in ("none", det):
                other = frac_percent(sum(Fraction(repr(model.tables[s.id][t][r])) for r in s.positive))
                if other != frac_percent(fa):
                    expected.append(other)
    assert numbers(text) == expected


def test_policy_threshold_text_states_gear_cost_over_injury_cost():
    text = Robot.fresh(spec(), 0).assess(COMBOS[0], "Library").explanations["policy_belief"]
    assert numbers(text) == [50]  # 3 / (4 + 2)
