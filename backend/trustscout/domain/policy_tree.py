"""A policy over sensor readings, and its compact decision tree.

The policy maps every reading combination to a recommendation, or to ``None`` where the
model gives the combination zero probability (marked, never guessed).  The tree is the
smallest (fewest leaves) one found by trying every sensor at every node; readings that
lead to identical subtrees are grouped (``microphone ∈ {nobody, friendly}``), and
don't-care combinations are absorbed into whichever sibling keeps the tree smallest.

The rules read back unambiguously (the ``policy_readings`` template puts one rule per
sentence): a rule's conditions are joined by ``", and "`` and a condition that allows
several readings of one sensor is an ``"either … or …"`` group, so

    my camera detects no one armed, and either my microphone hears no one talking or my
    microphone hears a friendly conversation, and my NBC sensor detects no … hazard

has one reading only (``and`` never hides inside an ``or`` group, nor ``or`` between
conditions).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache

from trustscout.domain.sensors import Sensor
from trustscout.domain.types import GEAR, NO_GEAR, Action, Reading, SensorId, parse_combo_key

PolicyMap = Mapping[str, Action | None]


@dataclass(frozen=True)
class Leaf:
    action: Action | None


@dataclass(frozen=True)
class Split:
    sensor: SensorId
    branches: tuple[tuple[tuple[Reading, ...], Node], ...]


Node = Leaf | Split


def leaves(node: Node) -> int:
    if isinstance(node, Leaf):
        return 1
    return sum(leaves(child) for _, child in node.branches)


def build_tree(policy: PolicyMap, sensors: Sequence[Sensor]) -> Node:
    rows = tuple(
        (tuple(parse_combo_key(k)[s.id] for s in sensors), a) for k, a in sorted(policy.items())
    )
    index = {s.id: i for i, s in enumerate(sensors)}
    readings = {s.id: s.readings for s in sensors}

    @cache
    def best(
        subset: tuple[tuple[tuple[Reading, ...], Action | None], ...],
        remaining: tuple[SensorId, ...],
    ) -> Node:
        actions = {a for _, a in subset if a is not None}
        if len(actions) <= 1 or not remaining:
            if len(actions) > 1:
                raise ValueError("policy is not a function of the sensors given")
            return Leaf(next(iter(actions)) if actions else None)
        candidates: list[Node] = []
        for s in remaining:
            rest = tuple(r for r in remaining if r != s)
            parts: list[tuple[Reading, Node]] = []
            for reading in readings[s]:
                part = tuple(row for row in subset if row[0][index[s]] == reading)
                parts.append((reading, best(part, rest)))
            candidates.append(_group(s, parts))
        return min(candidates, key=leaves)

    return best(rows, tuple(s.id for s in sensors))


def _group(sensor: SensorId, parts: list[tuple[Reading, Node]]) -> Node:
    """Merge readings with equal subtrees; don't-care leaves join the first decided sibling."""
    decided = [(r, n) for r, n in parts if n != Leaf(None)]
    if not decided:
        return Leaf(None)
    groups: list[tuple[list[Reading], Node]] = []
    for reading, node in parts:
        target = node if node != Leaf(None) else decided[0][1]
        for members, existing in groups:
            if existing == target:
                members.append(reading)
                break
        else:
            groups.append(([reading], target))
    if len(groups) == 1:
        return groups[0][1]
    return Split(sensor, tuple((tuple(m), n) for m, n in groups))


def paths_to(node: Node, action: Action) -> list[list[tuple[SensorId, tuple[Reading, ...]]]]:
    """Conjunctions (sensor ∈ readings) that lead to ``action``: the tree as rules."""
    if isinstance(node, Leaf):
        return [[]] if node.action == action else []
    out: list[list[tuple[SensorId, tuple[Reading, ...]]]] = []
    for group, child in node.branches:
        for path in paths_to(child, action):
            out.append([(node.sensor, group), *path])
    return out


Rule = list[tuple[SensorId, tuple[Reading, ...]]]


def _covers(rule: Rule, combo: Mapping[SensorId, Reading]) -> bool:
    return all(combo[s] in group for s, group in rule)


def simplify(rules: list[Rule], policy: PolicyMap, action: Action) -> list[Rule]:
    """Drop every condition a rule does not need: the rule set must still pick out exactly
    the combinations with ``action`` (don't-care combinations may fall either way)."""
    combos = [(parse_combo_key(k), a) for k, a in policy.items() if a is not None]

    def exact(candidate: list[Rule]) -> bool:
        return all(any(_covers(r, c) for r in candidate) == (a == action) for c, a in combos)

    out = [list(r) for r in rules]
    for i in range(len(out)):
        for literal in list(out[i]):
            trial = [r if j != i else [x for x in r if x != literal] for j, r in enumerate(out)]
            if exact(trial):
                out = trial
    unique: list[Rule] = []
    for r in out:
        if r not in unique:
            unique.append(r)
    return unique


def describe(
    node: Node,
    sensors: Sequence[Sensor],
    phrases: Mapping[SensorId, Mapping[Reading, str]],
    policy: PolicyMap | None = None,
) -> tuple[Action | None, list[str]]:
    """The rule list for the side with fewer rules: ``(action, ["clause and clause", ...])``.

    ``(action, [])`` means that action is recommended whatever the sensors read.  With the
    policy given, each rule is stripped of conditions the rule set does not need.
    """
    gear, no_gear = paths_to(node, GEAR), paths_to(node, NO_GEAR)
    if not gear and not no_gear:
        return None, []
    if not no_gear:
        return GEAR, []
    if not gear:
        return NO_GEAR, []
    action: Action = GEAR if len(gear) <= len(no_gear) else NO_GEAR
    chosen = gear if action == GEAR else no_gear
    if policy is not None:
        chosen = simplify(chosen, policy, action)
    by_id = {s.id: s for s in sensors}
    clauses = []
    for path in chosen:
        parts = []
        for sensor_id, group in path:
            names = [phrases[sensor_id][r] for r in group if r in by_id[sensor_id].readings]
            parts.append(names[0] if len(names) == 1 else "either " + " or ".join(names))
        clauses.append(CONDITION_JOIN.join(parts))
    return action, clauses


#: Between the conditions of one rule (see the module docstring).
CONDITION_JOIN = ", and "
