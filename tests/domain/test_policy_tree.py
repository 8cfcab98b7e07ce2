from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
from tests.support.models import SENSORS, model_2016, spec

from trustscout.domain.policy_tree import Leaf, Split, build_tree, leaves, paths_to, simplify
from trustscout.domain.robot import Robot
from trustscout.domain.types import combo_key, parse_combo_key

ORDER = tuple(s.id for s in SENSORS)
KEYS = [combo_key(c, ORDER) for c in model_2016().combinations()]


def classify(node, combo):
    while isinstance(node, Split):
        node = next(child for group, child in node.branches if combo[node.sensor] in group)
    return node.action


@given(st.lists(st.sampled_from(["gear", "no_gear", None]), min_size=len(KEYS), max_size=len(KEYS)))
def test_the_tree_reproduces_the_policy_on_every_possible_combination(actions):
    policy = dict(zip(KEYS, actions, strict=True))
    tree = build_tree(policy, SENSORS)
    for key, action in policy.items():
        if action is not None:
            assert classify(tree, parse_combo_key(key)) == action


@given(st.lists(st.sampled_from(["gear", "no_gear"]), min_size=len(KEYS), max_size=len(KEYS)))
def test_simplified_rules_still_pick_out_exactly_the_gear_combinations(actions):
    policy = dict(zip(KEYS, actions, strict=True))
    tree = build_tree(policy, SENSORS)
    rules = simplify(paths_to(tree, "gear"), policy, "gear")
    for key, action in policy.items():
        combo = parse_combo_key(key)
        covered = any(all(combo[s] in g for s, g in rule) for rule in rules)
        assert covered == (action == "gear")


def test_a_constant_policy_is_one_leaf():
    tree = build_tree({k: "no_gear" for k in KEYS}, SENSORS)
    assert tree == Leaf("no_gear") and leaves(tree) == 1


def test_the_2016_policy_is_nbc_or_camera_and_microphone():
    policy, tree, action, clauses = Robot.fresh(spec(), 0).policy()
    # By hand from the 2016 tables: gear iff the NBC sensor fires, or camera and microphone both do.
    for key, rec in policy.items():
        c = parse_combo_key(key)
        expected = c["nbc"] == "true" or (c["camera"] == "true" and c["microphone"] == "suspicious")
        assert rec == ("gear" if expected else "no_gear"), key
    assert action == "gear" and len(clauses) == 2
    assert leaves(tree) == 4


def test_impossible_combinations_are_marked_not_guessed():
    model = model_2016()
    never = {t: {"true": 0.0, "false": 1.0} for t in model.threats}
    s = spec(model.with_table("camera", never))
    policy, *_ = Robot.fresh(s, 0).policy()
    for key, rec in policy.items():
        assert (rec is None) == (parse_combo_key(key)["camera"] == "true")
