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


@given(st.integers(0, 10**6), st.integers(1, 10**6))
def test_percent_of_an_exact_ratio_rounds_its_halves_up(a, b):
    from fractions import Fraction

    x = Fraction(a, b)
    assert percent(x) == (100 * a * 2 + b) // (2 * b)  # ⌊100·a/b + ½⌋ in integers


def test_exact_halves_round_up_where_the_float_would_not():
    from fractions import Fraction

    assert 0.6 / 24 < 0.025 and percent(0.6 / 24) == 2  # the binary float lies just below
    assert percent(Fraction(6, 10) / 24) == 3  # the rational it stands for is 2.5% exactly
    assert percent(Fraction(-1, 40)) == -3 and percent(Fraction(1, 200)) == 1
