from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from tests.domain.learning.learning_support import broken_camera, learning_spec
from tests.support.models import TABLES_2016

from trustscout.domain.learning.spec import LearningSpec, ModelBasedSpec
from trustscout.domain.robot import Robot
from trustscout.domain.world import sample_readings

READ = {"camera": "false", "microphone": "suspicious", "nbc": "false"}


def run_armed(robot: Robot, n: int, seed: int = 3) -> None:
    rng = np.random.default_rng(seed)
    world = broken_camera()
    for i in range(n):
        readings = sample_readings(world, "armed", rng)
        a = robot.assess(readings, f"House {i}")
        robot.report_outcome(a, "armed", a.recommendation)


def test_at_step_zero_the_believed_model_is_the_prior_model():
    robot = Robot.fresh(learning_spec("model_based"), 0)
    assert robot.model.to_json() == TABLES_2016


def test_broken_camera_prior_weight_10_learns_the_miss_rate_within_005_after_500_armed():
    robot = Robot.fresh(learning_spec("model_based", model_based=ModelBasedSpec(prior_weight=10)), 0)
    run_armed(robot, 500)
    miss = robot.model.p("camera", "armed", "false")
    assert abs(miss - 1.0) <= 0.05
    # By hand: (w·0.05 + n) / (w + n) with w = 10, n = 500.
    assert Fraction(miss).limit_denominator(10**6) == Fraction(Fraction(1, 2) + 500, 510)


def test_learning_none_never_changes_the_believed_model():
    spec = learning_spec("none")
    robot = Robot.fresh(spec, 0)
    run_armed(robot, 60)
    assert robot.model.to_json() == TABLES_2016
    assert robot.state()["learning"] == {}


def test_a_learned_model_changes_the_advice_and_the_O_text():
    robot = Robot.fresh(learning_spec("model_based"), 0)
    before = robot.assess(READ, "Bank")
    assert before.recommendation == "no_gear"
    assert "camera misses armed gunmen 5%" in before.explanations["O"]
    run_armed(robot, 40)
    after = robot.assess(READ, "Bank")
    assert after.recommendation == "gear"
    miss = round(100 * robot.model.p("camera", "armed", "false"))
    assert f"camera misses armed gunmen {miss}%" in after.explanations["O"]


events = st.lists(
    st.tuples(
        st.sampled_from(["none", "armed", "nbc"]),
        st.sampled_from(["true", "false"]),
        st.sampled_from(["nobody", "friendly", "suspicious"]),
        st.sampled_from(["true", "false"]),
    ),
    max_size=40,
)


@settings(max_examples=40, deadline=None)
@given(events, st.sampled_from(["counts", "exponential"]), st.floats(0.5, 50), st.floats(0.01, 0.9))
def test_every_row_stays_a_probability_distribution(evs, update, weight, rate):
    spec = learning_spec("model_based", model_based=ModelBasedSpec(update, weight, rate))
    robot = Robot.fresh(spec, 0)
    for threat, cam, mic, nbc in evs:
        a = robot.assess({"camera": cam, "microphone": mic, "nbc": nbc}, "x")
        robot.report_outcome(a, threat, "gear")
    for table in robot.model.tables.values():
        for row in table.values():
            assert all(p >= 0 for p in row.values())
            assert abs(sum(row.values()) - 1) < 1e-9


@settings(max_examples=40, deadline=None)
@given(events, st.integers(1, 30))
def test_counts_are_the_prior_worth_w_observations_plus_the_data(evs, weight):
    robot = Robot.fresh(learning_spec("model_based", model_based=ModelBasedSpec("counts", weight)), 0)
    for threat, cam, mic, nbc in evs:
        a = robot.assess({"camera": cam, "microphone": mic, "nbc": nbc}, "x")
        robot.report_outcome(a, threat, "no_gear")
    for t in ("none", "armed", "nbc"):
        n = [e for e in evs if e[0] == t]
        hits = sum(1 for e in n if e[2] == "suspicious")
        expected = (weight * Fraction(str(TABLES_2016["microphone"][t]["suspicious"])) + hits) / (weight + len(n))
        assert abs(robot.model.p("microphone", t, "suspicious") - float(expected)) < 1e-12


def test_compliance_learning_is_off_by_default_and_counts_when_on():
    robot = Robot.fresh(learning_spec("model_based"), 0)
    a = robot.assess(READ, "x")
    robot.report_outcome(a, "none", "gear")  # ignored the advice
    assert robot.reward.compliance == 1.0
    spec = learning_spec("model_based", learn_compliance=True, compliance_prior_weight=4.0)
    robot = Robot.fresh(spec, 0)
    for _ in range(4):
        a = robot.assess(READ, "x")
        robot.report_outcome(a, "none", "gear" if a.recommendation == "no_gear" else "no_gear")
    assert robot.reward.compliance == (4 * 1.0 + 0) / (4 + 4)
    assert "so far you have followed it 0 of 4 times" in robot.assess(READ, "x").explanations["compliance_model"]


def test_state_round_trips_with_learning_data():
    robot = Robot.fresh(learning_spec("model_based"), 5)
    run_armed(robot, 7)
    again = Robot.restore(robot.spec, robot.state())
    assert again.digest() == robot.digest()
    assert again.assess(READ, "x").explanations == robot.assess(READ, "x").explanations
    assert LearningSpec("none").learns is False


def test_robots_restored_from_the_same_state_do_not_share_what_one_of_them_learns():
    """Robots restored with the same model share its parsed form and policy (a cache): one
    robot's learning must not change what another, still at the old state, believes."""
    spec = learning_spec("model_based")
    start = Robot.fresh(spec, 0).state()
    learner, bystander = Robot.restore(spec, start), Robot.restore(spec, start)
    assert bystander.assess(READ, "Bank").recommendation == "no_gear"
    run_armed(learner, 40)
    assert learner.assess(READ, "Bank").recommendation == "gear"
    assert bystander.model.to_json() == TABLES_2016
    assert bystander.assess(READ, "Bank").recommendation == "no_gear"
    assert Robot.restore(spec, start).assess(READ, "Bank").recommendation == "no_gear"
    assert "camera misses armed gunmen 5%" in Robot.restore(spec, start).assess(READ, "Bank").explanations["O"]


@settings(deadline=None, max_examples=60)
@example(weight=20, readings=["nobody", "friendly", "nobody", "friendly"])  # 0.6/24 = 2.5% → 3%
@given(
    st.integers(1, 80).map(lambda k: k / 2),
    st.lists(st.sampled_from(["nobody", "friendly", "suspicious"]), min_size=1, max_size=12),
)
def test_learned_rates_are_rounded_from_the_exact_counts(weight, readings):
    """The O text's microphone false-alarm rate is ``(w·0.03 + n_suspicious)/(w + n)`` rounded
    half up exactly — the config's decimals and integer counts, not the binary float."""
    from tests.domain.learning.learning_support import EXPLAINER
    from tests.support.models import model_2016, reward, threat_space

    from trustscout.domain.robot import RobotSpec

    ls = LearningSpec("model_based", model_based=ModelBasedSpec(prior_weight=weight))
    robot = Robot.fresh(RobotSpec(threat_space(), model_2016(), reward(), EXPLAINER, ls), 0)
    for i, mic in enumerate(readings):
        r = {"camera": "false", "microphone": mic, "nbc": "false"}
        robot.report_outcome(robot.assess(r, f"b{i}"), "none", "no_gear")
    w = Fraction(repr(weight))
    rate = (w * Fraction(3, 100) + readings.count("suspicious")) / (w + len(readings))
    expected = int(rate * 100 + Fraction(1, 2))
    text = robot.assess({"camera": "false", "microphone": "nobody", "nbc": "false"}, "Bank").explanations["O"]
    assert f"My microphone misses armed gunmen 7% of the time and raises a false alarm {expected}%" in text
