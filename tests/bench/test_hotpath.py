"""``bench.hotpath`` measures the service calls a whole participant makes, on both databases."""

from __future__ import annotations

import pytest
from bench.hotpath import measure


@pytest.mark.parametrize("kind", ["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def test_it_times_every_kind_of_call_of_a_whole_session(kind: str) -> None:
    out = measure(kind, participants=1, profile=None)
    kinds = set(out["by_call"])
    # one participant: arrival and every step kind of the demo (questions depend on the condition)
    assert {"arrive", "submit consent", "submit encounter", "submit outcome", "submit survey"} <= kinds
    assert out["by_call"]["arrive"]["n"] == 1
    assert out["calls"] == sum(row["n"] for row in out["by_call"].values())
    assert 0 < out["cpu_ms_per_call"] < 1000
