from __future__ import annotations

from collections import Counter
from itertools import pairwise

import pytest

from trustscout.study.config.design import DesignCfg, enumerate_cells, williams_orders


@pytest.mark.parametrize("k", [2, 3, 4, 5, 6])
def test_williams_rows_form_a_balanced_latin_square(k):
    levels = [f"l{i}" for i in range(k)]
    rows = williams_orders(levels)
    assert len(rows) == (k if k % 2 == 0 else 2 * k)
    for row in rows:
        assert sorted(row) == levels
    for pos in range(k):  # each level equally often in each position
        assert len(set(Counter(r[pos] for r in rows).values())) == 1
    follows = Counter(pair for r in rows for pair in pairwise(r))
    assert (
        len(follows) == k * (k - 1) and len(set(follows.values())) == 1
    )  # first-order carry-over balance


def test_cells_cross_between_factors_and_within_orders():
    design = DesignCfg(
        between={"explanation": ["none", "confidence"]},
        within={"ability": ["good", "broken_camera"]},
    )
    cells = enumerate_cells(design)
    assert len(cells) == 2 * 2
    cell = cells[1]
    assert cell.factors()["ability"] in ("good>broken_camera", "broken_camera>good")
    first, second = cell.levels_for_mission(0)["ability"], cell.levels_for_mission(1)["ability"]
    assert {first, second} == {"good", "broken_camera"}
    assert cell.levels_for_mission(2)["ability"] == first  # the order repeats over further missions


def test_explicit_cells_must_be_complete_and_distinct():
    with pytest.raises(ValueError, match="must give a level of every between factor"):
        DesignCfg(between={"a": ["x"], "b": ["y"]}, cells=[{"levels": {"a": "x"}}])
    with pytest.raises(ValueError, match="listed twice"):
        DesignCfg(between={"a": ["x"]}, cells=[{"levels": {"a": "x"}}, {"levels": {"a": "x"}}])
