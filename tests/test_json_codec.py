"""The fast JSON writer must store exactly what the stdlib one stored: the robot's state
(with integers beyond 64 bits), numpy scalars and non-ASCII text all come back unchanged."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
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



# -- request bodies ----------------------------------------------------------------------

#: What JSON.stringify can write: no lone surrogates, NUL aside, integers a double holds.
BROWSER_TEXT = st.text(st.characters(exclude_categories=("Cs",), exclude_characters="\x00"), max_size=20)
BROWSER_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**53), 2**53) | BROWSER_TEXT
    | st.floats(allow_nan=False, allow_infinity=False),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(BROWSER_TEXT, inner, max_size=4), max_leaves=20)


@pytest.mark.parametrize("text", [
    b'{"x": NaN}', b"[Infinity]", b"[-Infinity]", b'["\\ud800"]', b'["a\\udc00"]', b"[" + b"9" * 400 + b"]",
    b"[1e400]", b'["a\\u0000b"]', b'{"\\u0000": 1}', b'[[["\\u0000"]]]', b"[" * 2000 + b"]" * 2000,
])
def test_a_request_body_no_browser_writes_is_refused_as_invalid_json(text: bytes) -> None:
    with pytest.raises(json.JSONDecodeError):
        json_codec.loads_request(text)


@given(BROWSER_VALUES)
def test_any_body_a_browser_writes_reads_as_the_stdlib_reads_it(value: object) -> None:
    body = json.dumps(value).encode()
    assert json_codec.loads_request(body) == json.loads(body)


def test_a_literal_backslash_u0000_is_text_not_nul() -> None:
    assert json_codec.loads_request(b'["\\\\u0000"]') == ["\\u0000"]
