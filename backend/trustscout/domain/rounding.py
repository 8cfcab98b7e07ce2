"""The one rounding rule for every number a participant reads.

Integer percent, round half up, no cap: ``percent(0.995) == 100`` and
``percent(0.005) == 1``.  The rule is applied to the **exact** value the number names.
Where that value is a ratio of counts (a learned sensor rate ``(w·O₀ + n_r)/(w + n)``, a
share of buildings) the caller passes a ``fractions.Fraction`` built from the counts and
the config's decimals, so an exact half such as 0.6/24 = 2.5% shows as 3%, never as the
2% its binary float 0.02499… would round to.  A float is converted exactly
(``Decimal(x)``): for a number that only exists as a float (a Q value, a posterior) the
float *is* the model's number.
"""

from __future__ import annotations

from decimal import ROUND_HALF_UP, Decimal
from fractions import Fraction

Number = float | int | Fraction


def _half_up(x: Fraction) -> int:
    """Round half away from zero, as ``ROUND_HALF_UP`` does: ⌊|x| + ½⌋ with the sign of x.

    In integers, ``⌊a/b + ½⌋ = (2a + b) // 2b`` for a ≥ 0, b > 0 (Fraction keeps b > 0).
    """
    a, b = x.numerator, x.denominator
    if a >= 0:
        return (2 * a + b) // (2 * b)
    return -((2 * -a + b) // (2 * b))


def percent(probability: Number) -> int:
    if isinstance(probability, Fraction):
        return _half_up(probability * 100)
    return int((Decimal(probability) * 100).quantize(Decimal(1), rounding=ROUND_HALF_UP))


def whole(value: Number) -> int:
    """Round a count-like number (minutes, ratios' integer part) half up."""
    if isinstance(value, Fraction):
        return _half_up(value)
    return int(Decimal(value).quantize(Decimal(1), rounding=ROUND_HALF_UP))


def one_decimal(value: Number) -> str:
    """Round to one decimal, half up, as text (for ratios such as ``3.2``)."""
    if isinstance(value, Fraction):
        tenths = _half_up(value * 10)
        sign = "-" if tenths < 0 else ""
        return f"{sign}{abs(tenths) // 10}.{abs(tenths) % 10}"
    return str(Decimal(value).quantize(Decimal("0.1"), rounding=ROUND_HALF_UP))
