"""The one rounding rule for every number a participant reads.

Integer percent, round half up, no cap: ``percent(0.995) == 100`` and
``percent(0.005) == 1``.  The float is converted exactly (``Decimal(x)``), so the
rule is applied to the model's own binary number, not to a re-rounded copy of it.
"""

from __future__ import annotations

from decimal import ROUND_HALF_UP, Decimal


def percent(probability: float) -> int:
    return int((Decimal(probability) * 100).quantize(Decimal(1), rounding=ROUND_HALF_UP))


def whole(value: float) -> int:
    """Round a count-like number (minutes, ratios' integer part) half up."""
    return int(Decimal(value).quantize(Decimal(1), rounding=ROUND_HALF_UP))


def one_decimal(value: float) -> str:
    """Round to one decimal, half up, as text (for ratios such as ``3.2``)."""
    return str(Decimal(value).quantize(Decimal("0.1"), rounding=ROUND_HALF_UP))
