"""Choosing a cell from counts: balanced least-filled, random, fixed."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from trustscout.study.assignment import AssignmentError, choose_cell

CELLS = ["a", "b", "c"]


def test_balanced_takes_the_least_filled_cell() -> None:
    assert choose_cell("balanced", CELLS, {"a": 3, "b": 1, "c": 2}, 0.99).cell_id == "b"


def test_balanced_breaks_ties_by_the_draw_over_tied_cells_in_order() -> None:
    counts = {"a": 1, "b": 0, "c": 0}
    assert choose_cell("balanced", CELLS, counts, 0.0).cell_id == "b"
    assert choose_cell("balanced", CELLS, counts, 0.5).cell_id == "c"
    assert choose_cell("balanced", CELLS, counts, 0.5).inputs["tied"] == ["b", "c"]


@given(st.lists(st.floats(min_value=0, max_value=0.999999), min_size=1, max_size=200))
def test_sequential_balanced_arrivals_never_differ_by_more_than_one(draws: list[float]) -> None:
    counts = dict.fromkeys(CELLS, 0)
    for u in draws:
        counts[choose_cell("balanced", CELLS, counts, u).cell_id] += 1
    assert max(counts.values()) - min(counts.values()) <= 1
    assert sum(counts.values()) == len(draws)


def test_random_maps_the_draw_uniformly_and_fixed_ignores_counts() -> None:
    assert [choose_cell("random", CELLS, {}, u).cell_id for u in (0.0, 0.34, 0.67)] == CELLS
    assert choose_cell("fixed", CELLS, {"b": 99}, 0.1, fixed="b").cell_id == "b"


def test_bad_inputs_are_refused() -> None:
    with pytest.raises(AssignmentError):
        choose_cell("fixed", CELLS, {}, 0.1, fixed="z")
    with pytest.raises(AssignmentError):
        choose_cell("balanced", CELLS, {}, 1.0)
    with pytest.raises(AssignmentError):
        choose_cell("balanced", [], {}, 0.1)
