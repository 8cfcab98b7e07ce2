from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
from tests.support.models import frac_percent

from trustscout.domain.rounding import percent


def test_half_rounds_up_and_nothing_is_capped():
    assert percent(0.125) == 13  # 12.5 exactly
    assert percent(0.995) == 99  # 0.995 is 0.99499999… in binary: the model's number rounds down
    assert percent(0.9951) == 100
    assert percent(0.004) == 0 and percent(0.005) == 1


@given(st.floats(0, 1))
def test_percent_is_round_half_up_of_the_exact_float(x):
    assert percent(x) == frac_percent(x)
