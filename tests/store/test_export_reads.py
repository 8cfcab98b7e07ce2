"""The export's fast JSON decoding reads stored JSON exactly as ``json.loads`` does."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from trustscout.store.export_reads import iso_text, loads, memo_loads

values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=12,
)


def same(a: Any, b: Any) -> bool:
    """Equal, with NaN equal to itself (json.loads reads ``NaN``)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return bool(type(a) is type(b) and (a == b if not isinstance(a, list | dict) else json.dumps(a) == json.dumps(b)))


@settings(max_examples=200, deadline=None)
@given(values, st.sampled_from(["", " ", "\n", "\t "]), st.booleans())
def test_stored_json_decodes_as_json_loads_decodes_it(value: Any, pad: str, compact: bool) -> None:
    text = json.dumps(value, separators=(",", ":") if compact else None, ensure_ascii=compact)
    for t in (text, pad + text, text + pad):
        assert same(loads(t), json.loads(t))
        assert same(memo_loads()(t), json.loads(t))


def test_a_memoised_text_gives_the_same_value_every_time() -> None:
    decode = memo_loads(max_texts=2, max_len=10)
    texts = ['{"a": 1}', "[1, 2]", '"a long text beyond ten"', "[3]", '{"a": 1}']
    assert [decode(t) for t in texts] == [json.loads(t) for t in texts]
    assert math.isnan(decode("NaN"))  # read as json.loads reads it


@pytest.mark.parametrize("bad", ["", "{", "[1,]", "1 2", "nul"])
def test_bad_json_fails_as_json_loads_fails(bad: str) -> None:
    with pytest.raises(json.JSONDecodeError):
        json.loads(bad)
    with pytest.raises(json.JSONDecodeError):
        loads(bad)


@pytest.mark.parametrize(("stored", "iso"), [
    ("2026-05-04 09:00:04.774000", "2026-05-04T09:00:04.774000Z"),  # SQLite, naive UTC
    ("2026-05-04 09:00:00.000000", "2026-05-04T09:00:00Z"),
    ("2026-05-04 09:00:00", "2026-05-04T09:00:00Z"),
    ("2026-05-04 11:00:04.5+02", "2026-05-04T09:00:04.500000Z"),  # PostgreSQL text with an offset
    ("2026-05-04 09:00:04.774+00", "2026-05-04T09:00:04.774000Z"),
])
def test_stored_times_become_iso_utc_text(stored: str, iso: str) -> None:
    assert iso_text(stored) == iso
