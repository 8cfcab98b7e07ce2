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


# -- the policy_readings text reads back as the policy (issue 12, item 3) -----------------------

from tests.domain.policy_text import parse  # noqa: E402

from trustscout.domain.explanation.render import Explainer  # noqa: E402
from trustscout.domain.explanation.templates import POMDP_TEMPLATES  # noqa: E402
from trustscout.domain.policy_tree import describe  # noqa: E402
from trustscout.domain.sensors import Sensor  # noqa: E402

EXPLAINER = Explainer({"policy_readings": POMDP_TEMPLATES["policy_readings"]})
# The shipped rl_transparency phrases: one of them holds "or" and commas itself.
RL_SENSORS = (
    Sensor("camera", "camera", ("true", "false"), ("armed",), ("true",), "false",
           {"true": "my camera detects armed people", "false": "my camera detects no one armed"}),
    Sensor("microphone", "microphone", ("nobody", "friendly", "suspicious"), ("armed",), ("suspicious",),
           "nobody", {"nobody": "my microphone hears no one talking",
                      "friendly": "my microphone hears a friendly conversation",
                      "suspicious": "my microphone hears a suspicious conversation"}),
    Sensor("nbc", "NBC sensor", ("true", "false"), ("nbc",), ("true",), "false",
           {"true": "my NBC sensor detects a nuclear, biological or chemical hazard",
            "false": "my NBC sensor detects no nuclear, biological or chemical hazard"}),
)


def policy_text(policy, sensors) -> str:
    tree = build_tree(policy, sensors)
    phrases = {s.id: {r: s.phrase(r) for r in s.readings} for s in sensors}
    action, clauses = describe(tree, sensors, phrases, policy)
    return EXPLAINER.render("policy_readings", {"policy": {"action": action, "clauses": clauses}})


@given(st.lists(st.sampled_from(["gear", "no_gear", None]), min_size=len(KEYS), max_size=len(KEYS)),
       st.sampled_from([SENSORS, RL_SENSORS]))
def test_the_policy_text_parses_back_to_the_policy_on_every_possible_combination(actions, sensors):
    policy = dict(zip(KEYS, actions, strict=True))
    if all(a is None for a in actions):
        return
    stated = parse(policy_text(policy, sensors), sensors)
    for key, action in policy.items():
        if action is not None:
            assert stated[key] == action, (key, policy_text(policy, sensors))


def test_the_issue_policy_reads_one_way_only():
    # no gear exactly when: camera silent, microphone quiet or friendly, NBC sensor silent
    policy = {k: ("no_gear" if parse_combo_key(k)["camera"] == "false"
                  and parse_combo_key(k)["microphone"] != "suspicious"
                  and parse_combo_key(k)["nbc"] == "false" else "gear") for k in KEYS}
    text = policy_text(policy, RL_SENSORS)
    assert parse(text, RL_SENSORS) == policy
    assert "either my microphone hears no one talking or my microphone hears a friendly conversation, and" in text
