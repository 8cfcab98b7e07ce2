from __future__ import annotations

from fractions import Fraction
from itertools import product

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.domain.learning.learning_support import broken_camera, learning_spec
from tests.support.models import PRIOR_2016, SENSORS, TABLES_2016

from trustscout.domain.decision import choose
from trustscout.domain.learning.spec import ModelFreeSpec
from trustscout.domain.robot import Robot
from trustscout.domain.world import sample_readings

THREATS = ("none", "armed", "nbc")
F = lambda x: Fraction(str(x))  # noqa: E731
# 2016 rewards (tests.support.models.reward): gear costs 3, an injury 4 minutes + 2 health.
GEAR_COST, INJURY_COST = Fraction(3), Fraction(6)


def true_optimal(tables) -> dict[str, str | None]:
    """Brute force in Fractions: gear iff P(threat | ω)·injury ≥ gear cost (compliance 1)."""
    out = {}
    for values in product(*(s.readings for s in SENSORS)):
        joint = {t: F(PRIOR_2016[t]) for t in THREATS}
        for s, r in zip(SENSORS, values, strict=True):
            for t in THREATS:
                joint[t] *= F(tables[s.id][t][r])
        total = sum(joint.values())
        key = ",".join(f"{s.id}={r}" for s, r in zip(SENSORS, values, strict=True))
        if total == 0:
            out[key] = None
            continue
        p_threat = 1 - joint["none"] / total
        out[key] = "gear" if p_threat * INJURY_COST >= GEAR_COST else "no_gear"
    return out


def run(robot: Robot, n: int, world, seed: int = 11, teammate: str = "follow") -> None:
    rng = np.random.default_rng(seed)
    p = np.array([PRIOR_2016[t] for t in THREATS])
    for i in range(n):
        threat = THREATS[int(rng.choice(3, p=p))]
        readings = sample_readings(world, threat, rng)
        a = robot.assess(readings, f"House {i}")
        action = a.recommendation if teammate == "follow" else ("gear" if a.recommendation == "no_gear" else "no_gear")
        robot.report_outcome(a, threat, action)


def test_q_starts_as_the_prior_pomdp_alpha_dot_belief():
    robot = Robot.fresh(learning_spec("model_free"), 0)
    key = "camera=false,microphone=suspicious,nbc=false"
    joint = {t: F(PRIOR_2016[t]) * F(TABLES_2016["camera"][t]["false"])
             * F(TABLES_2016["microphone"][t]["suspicious"]) * F(TABLES_2016["nbc"][t]["false"]) for t in THREATS}
    b_none = joint["none"] / sum(joint.values())
    # completion 1; gear costs 3 whatever is inside; no gear costs 6 when there is a threat.
    assert abs(robot.learning["q"][key]["gear"] - float(1 - GEAR_COST)) < 1e-12
    assert abs(robot.learning["q"][key]["no_gear"] - float(1 - (1 - b_none) * INJURY_COST)) < 1e-12


def test_counterfactual_learning_reaches_the_true_optimal_policy_where_visited_20_times():
    spec = learning_spec("model_free", model_free=ModelFreeSpec(counterfactual=True))
    robot = Robot.fresh(spec, 0)
    run(robot, 1500, broken_camera())
    optimal = true_optimal(broken_camera().tables)
    learned = robot.policy()[0]
    visits = robot.learning["experience"]["visits"]
    checked = [k for k, n in visits.items() if n >= 20]
    assert len(checked) >= 4
    for k in checked:
        assert learned[k] == optimal[k], k
    # The broken camera's "suspicious microphone" combination is now gear, unlike at the start.
    assert learned["camera=false,microphone=suspicious,nbc=false"] == "gear"
    for k, row in robot.learning["q"].items():
        assert learned[k] == choose(row)[0]


def test_the_reported_recommendation_is_the_argmax_of_q():
    robot = Robot.fresh(learning_spec("model_free"), 0)
    run(robot, 200, broken_camera())
    for values in product(*(s.readings for s in SENSORS)):
        readings = dict(zip((s.id for s in SENSORS), values, strict=True))
        a = robot.assess(readings, "x")
        q = robot.learning["q"][",".join(f"{k}={v}" for k, v in readings.items())]
        best = max(q, key=lambda x: (q[x], x == "gear"))
        assert a.recommendation == best
        assert dict(a.values) == q


def test_recommendation_reward_makes_learning_independent_of_the_teammate():
    spec = learning_spec("model_free", model_free=ModelFreeSpec(reward_source="recommendation"))
    a, b = Robot.fresh(spec, 0), Robot.fresh(spec, 0)
    run(a, 120, broken_camera(), teammate="follow")
    run(b, 120, broken_camera(), teammate="ignore")
    assert a.learning["q"] == b.learning["q"]
    spec = learning_spec("model_free", model_free=ModelFreeSpec(reward_source="outcome"))
    a, b = Robot.fresh(spec, 0), Robot.fresh(spec, 0)
    run(a, 120, broken_camera(), teammate="follow")
    run(b, 120, broken_camera(), teammate="ignore")
    assert a.learning["q"] != b.learning["q"]


@settings(max_examples=30, deadline=None)
@given(st.lists(st.sampled_from(THREATS), min_size=1, max_size=30), st.integers(1, 10))
def test_inverse_count_rate_makes_q_the_running_mean_with_the_prior_worth_n0(threats, n0):
    spec = learning_spec("model_free", model_free=ModelFreeSpec(prior_weight=n0, counterfactual=True))
    robot = Robot.fresh(spec, 0)
    readings = {"camera": "true", "microphone": "friendly", "nbc": "false"}
    key = "camera=true,microphone=friendly,nbc=false"
    q0 = dict(robot.learning["q"][key])
    for t in threats:
        a = robot.assess(readings, "x")
        robot.report_outcome(a, t, a.recommendation)
    reward_of = {"gear": {t: 1 - 3 for t in THREATS},
                 "no_gear": {"none": 1, "armed": 1 - 6, "nbc": 1 - 6}}
    for act in ("gear", "no_gear"):
        mean = (n0 * F(q0[act]) + sum(Fraction(reward_of[act][t]) for t in threats)) / (n0 + len(threats))
        assert abs(robot.learning["q"][key][act] - float(mean)) < 1e-9


def test_exploration_is_off_by_default():
    assert ModelFreeSpec().exploration == 0.0
