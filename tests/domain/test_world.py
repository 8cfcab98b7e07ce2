from __future__ import annotations

from collections import Counter

from hypothesis import given, settings
from hypothesis import strategies as st
from tests.support.models import model_2016

from trustscout.domain.route import lookahead_next, scripted_order
from trustscout.domain.world import (
    Building,
    Mission,
    building_readings,
    sample_readings,
    sample_threats,
    world_rng,
)

MODEL = model_2016()


def mission(n: int = 5) -> Mission:
    return Mission(
        "m", "M", tuple(Building(f"b{i}", f"B{i}", "armed", (i * 100.0, 0.0)) for i in range(n))
    )


@given(st.integers(0, 2**32), st.integers(0, 20), st.integers(0, 20))
def test_a_buildings_readings_depend_only_on_the_world_seed_and_its_place(seed, m, b):
    building = Building("x", "X", "armed", (0, 0))
    one = building_readings(building, "working", MODEL, seed, m, b)
    two = building_readings(building, "working", MODEL, seed, m, b)
    assert one == two


def test_sampling_follows_the_true_model():
    rng = world_rng(7, 0)
    counts = Counter(sample_readings(MODEL, "armed", rng)["camera"] for _ in range(20000))
    assert abs(counts["true"] / 20000 - 0.95) < 0.01


def test_scripted_readings_win_over_sampling():
    scripted = {"broken": {"camera": "false", "microphone": "suspicious", "nbc": "false"}}
    building = Building("x", "X", "armed", (0, 0), scripted=scripted)
    assert building_readings(building, "broken", MODEL, 1, 0, 0) == scripted["broken"]


def test_an_error_schedule_redraws_from_the_world_stream():
    building = Building("x", "X", "armed", (0, 0))
    ok = building_readings(building, "working", MODEL, 3, 0, 0, lambda r: r["camera"] == "false")
    assert ok["camera"] == "false"


@settings(max_examples=30)
@given(st.integers(0, 1000))
def test_exact_threat_counts_are_met(seed):
    threats = sample_threats(
        ("none", "armed", "nbc"),
        {"none": 0.6, "armed": 0.2, "nbc": 0.2},
        15,
        world_rng(seed),
        {"armed": 3, "nbc": 1},
    )
    assert Counter(threats) == {"none": 11, "armed": 3, "nbc": 1}


def test_scripted_order_starts_at_the_marked_start():
    m = Mission("m", "M", mission().buildings, start=2)
    assert scripted_order(m) == [2, 0, 1, 3, 4]


def test_lookahead_plans_past_the_nearest_building():
    # Buildings on a line at 0, 100, …, 400; robot at 200, building 0 done.  One step ahead
    # 1 and 3 tie (the earlier-listed wins); two steps ahead 3 → 4 (200) beats 1 → 3 (300).
    one = lookahead_next(mission(), current=2, visited=[0, 2], horizon=1, speed=100)
    two = lookahead_next(mission(), current=2, visited=[0, 2], horizon=2, speed=100)
    assert (one.index, one.minutes) == (1, 1.0)
    assert (two.index, two.minutes) == (3, 1.0)
