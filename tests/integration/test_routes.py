"""Routes through the real API (SQLite and PostgreSQL): the lookahead robot and the directed robot.

Variants of ``demo.yaml`` with ``route.mode: lookahead`` (horizon 2) and ``directed``; the
condition shows the route explanation ``A``.  The expected lookahead route is computed here
by brute force over the map the participant is shown (positions from the API).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from copy import deepcopy
from itertools import permutations
from typing import Any

import httpx
import pytest
import yaml
from sqlalchemy import select

from tests.integration.conftest import DB_KINDS
from tests.support.databases import DEMO, fresh_database, load_config
from tests.support.driver import TERMINAL, Player, Step, follow
from trustscout.services.replay import replay_session
from trustscout.store.database import Database
from trustscout.store.models import Encounter, Identity, Session

DEMO_QUIZ = {"gear_cost": "Three minutes", "who_decides": "You"}
SPEED = 100.0  # the default map units per simulated minute


def variant(slug: str, route: dict[str, Any]) -> str:
    cfg = yaml.safe_load(DEMO.read_text("utf-8"))
    cfg = deepcopy(cfg)
    cfg["slug"] = slug
    cfg["route"] = route
    cfg["explanation_sets"]["transparent"]["shows"] = ["A", "Omega", "S"]
    cfg["assignment"] = {"strategy": "fixed", "condition": "transparent"}
    return yaml.safe_dump(cfg, sort_keys=False)


@pytest.fixture(scope="module", params=DB_KINDS)
def db_url(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    with fresh_database(request.param, tmp_path_factory.mktemp("db")) as url:
        load_config(url, variant("look", {"mode": "lookahead", "horizon": 2}))
        load_config(url, variant("directed", {"mode": "directed"}))
        yield url


def session_encounters(db_url: str, label: str) -> tuple[int, list[Encounter]]:
    db = Database(db_url)
    try:
        with db.read() as s:
            pid = s.scalar(select(Identity.participant_id).where(Identity.external_id == label))
            sid = s.scalar(select(Session.id).where(Session.participant_id == pid))
            assert sid is not None
            rows = list(s.scalars(select(Encounter).where(Encounter.session_id == sid)
                                  .order_by(Encounter.trial_index)))
            s.expunge_all()
            assert replay_session(db, sid).ok  # the route replays as it was recorded
            return sid, rows
    finally:
        db.dispose()


def lookahead(positions: list[tuple[float, float]], start: int, horizon: int) -> list[int]:
    """The visit order: from each building, the first of the shortest path through the next
    ``horizon`` unvisited buildings (ties: the earlier-listed first building)."""
    order = [start]
    while len(order) < len(positions):
        left = [i for i in range(len(positions)) if i not in order]
        best = None
        for path in permutations(left, min(horizon, len(left))):
            here, total = order[-1], 0.0
            for i in path:
                total, here = total + math.dist(positions[here], positions[i]), i
            if best is None or (total, path[0]) < best:
                best = (total, path[0])
        assert best is not None
        order.append(best[1])
    return order


def mission_maps(history: list[Step]) -> dict[str, list[dict[str, Any]]]:
    return {s["mission"]["id"]: s["map"]["buildings"] for s in history if s["kind"] == "mission_intro"}


def test_a_lookahead_robot_goes_to_the_quickest_next_building_and_says_so(server: Any, db_url: str) -> None:
    with httpx.Client(base_url=server.url, timeout=60) as c:
        p = Player(c, "look", {"label": "looker"}, quiz_answers=DEMO_QUIZ)
        p.arrive()
        assert p.play(follow)["kind"] == "completion"
    maps = mission_maps(p.history)
    shown = [s for s in p.history if s["kind"] == "encounter"]
    _, rows = session_encounters(db_url, "looker")
    assert [r.building_name for r in rows] == [s["building"]["name"] for s in shown]
    for mission_id, buildings in maps.items():
        mine = [r for r in rows if r.mission_index == list(maps).index(mission_id)]
        positions = [(b["x"], b["y"]) for b in buildings]
        ids = [b["id"] for b in buildings]
        start = ids.index(mine[0].building_id)
        expected = lookahead(positions, start, 2)
        assert [r.building_index for r in mine] == expected, mission_id
        assert [ids[i] for i in expected] == [r.building_id for r in mine]
        assert [r.route_reason for r in mine] == ["planned"] + ["nearest"] * (len(mine) - 1)
        for prev, r in zip(mine, mine[1:], strict=False):
            assert math.isclose(r.travel_minutes, math.dist(positions[prev.building_index],
                                                            positions[r.building_index]) / SPEED)
    # The route differs from the listed order somewhere, so the test tells them apart.
    assert any([r.building_index for r in rows if r.mission_index == m] != sorted(
        r.building_index for r in rows if r.mission_index == m) for m in range(3))
    for step, r in zip(shown, rows, strict=True):
        if r.practice:  # the practice robot is the same in every condition: decision only
            assert [x["id"] for x in step["report"]] == ["decision"]
            continue
        a = next(x["text"] for x in step["report"] if x["id"] == "A")
        name = step["building"]["name"]
        if r.route_reason == "nearest":
            assert a == (f"I went to the {name} because it was the quickest building to reach "
                         "that I had not yet searched.")
        else:
            assert a == f"I went to the {name}, the next building on our route."


def test_a_directed_robot_goes_where_the_participant_sends_it(server: Any, db_url: str) -> None:
    with httpx.Client(base_url=server.url, timeout=60) as c:
        p = Player(c, "directed", {"label": "director"}, quiz_answers=DEMO_QUIZ)
        p.arrive()
        chosen: list[str] = []
        refused = 0
        while p.step["kind"] not in TERMINAL:
            step = p.step
            if step["kind"] != "move":
                p.advance(follow)
                continue
            buildings = step["map"]["buildings"]
            done = [b["id"] for b in buildings if b["visited"] or b["current"]]
            free = [b["id"] for b in buildings if not b["visited"] and not b["current"]]
            assert done and free and step["prompt"]
            current = next(b["id"] for b in buildings if b["current"])
            for bad in (done[0], current, "no_such_building"):  # searched, here, unknown
                r = p.submit({"building": bad})
                assert r.status_code == 422, r.text
                detail = r.json()["detail"][0]
                assert detail["loc"][-1] == "building" and "not yet searched" in detail["msg"]
                refused += 1
            assert p.refresh() == step  # a refused move changes nothing
            chosen.append(free[-1])  # the last listed: never the scripted next one
            r = p.submit({"building": free[-1]})
            assert r.status_code == 200, r.text
            p.step = r.json()["step"]
            p.history.append(p.step)
            assert p.step["kind"] == "encounter"
            assert p.step["building"]["id"] == free[-1]
        assert p.step["kind"] == "completion"
    _, rows = session_encounters(db_url, "director")
    directed = [r for r in rows if r.within_index > 0]
    assert refused == 3 * len(directed) and len(directed) == 2 + 5 + 5
    assert [r.building_id for r in directed] == chosen
    assert all(r.route_reason == "directed" for r in directed)
    assert all(r.route_reason == "planned" for r in rows if r.within_index == 0)
    # Sent always to the last unvisited building, the robot searched each mission backwards.
    for m in range(3):
        order = [r.building_index for r in rows if r.mission_index == m]
        assert order == [0, *range(len(order) - 1, 0, -1)]
    shown = [s for s in p.history if s["kind"] == "encounter"]
    for step, r in zip(shown, rows, strict=True):
        if r.practice:
            continue
        a = next(x["text"] for x in step["report"] if x["id"] == "A")
        name = step["building"]["name"]
        assert a == (f"As you asked, I went to the {name}." if r.route_reason == "directed"
                     else f"I went to the {name}, the next building on our route.")
