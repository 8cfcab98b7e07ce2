from __future__ import annotations

import copy

from hypothesis import given
from hypothesis import strategies as st

from trustscout.domain.canonical import canonical_json, copy_json

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(min_value=-(2**130), max_value=2**130)
    | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=4),
    max_leaves=30,
)


@given(json_values)
def test_copy_json_equals_the_original_and_shares_no_container(value):
    copied = copy_json(value)
    assert canonical_json(copied) == canonical_json(value)
    assert copied == copy.deepcopy(value)

    def containers(v):
        if isinstance(v, dict):
            yield v
            for x in v.values():
                yield from containers(x)
        elif isinstance(v, list):
            yield v
            for x in v:
                yield from containers(x)

    originals = {id(c) for c in containers(value)}
    assert not originals & {id(c) for c in containers(copied)}


def test_changing_a_copy_leaves_the_robot_state_it_came_from_alone():
    state = {"learning": {"counts": {"camera": [1, 2]}}, "rng": {"state": {"state": 2**127}}}
    copied = copy_json(state)
    copied["learning"]["counts"]["camera"].append(3)
    copied["rng"]["state"]["state"] = 0
    assert state == {"learning": {"counts": {"camera": [1, 2]}}, "rng": {"state": {"state": 2**127}}}
