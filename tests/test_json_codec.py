"""The fast JSON writer must store exactly what the stdlib one stored: the robot's state
(with integers beyond 64 bits), numpy scalars and non-ASCII text all come back unchanged."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from trustscout import json_codec

SCALARS = (st.none() | st.booleans() | st.integers() | st.text()
           | st.floats(allow_nan=False, allow_infinity=False))
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4)
                      | st.dictionaries(st.text(max_size=8), inner, max_size=4), max_leaves=20)


@given(VALUES)
def test_any_json_value_reads_back_as_the_stdlib_would_have_stored_it(value: object) -> None:
    assert json_codec.loads(json_codec.dumps(value)) == json.loads(json.dumps(value))


def test_a_random_generator_state_keeps_its_big_integers_exactly() -> None:
    state = {"seed": 2**100 + 7, "pos": [1, 2**70]}
    assert json_codec.loads(json_codec.dumps(state)) == state


def test_numpy_scalars_and_integer_keys_are_written_not_refused() -> None:
    out = json_codec.loads(json_codec.dumps({"p": np.float64(0.25), 3: np.int64(4)}))
    assert out == {"p": 0.25, "3": 4}
    assert math.isclose(json_codec.loads(json_codec.dumps([np.float32(0.5)]))[0], 0.5)


def test_body_bytes_are_utf8_json() -> None:
    assert json_codec.dumps_bytes({"t": "Gebäude ✓"}).decode("utf-8") == '{"t":"Gebäude ✓"}'
