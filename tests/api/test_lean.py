"""The lean step and question routes (api/lean.py) answer exactly as the FastAPI routes they
stand in front of: the same status and body for every malformed or refused request, and a
step accepted through one is the step the other replays for the same submission."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests.support.databases import fresh_database, load_config
from tests.support.driver import Player, follow
from trustscout import app as app_module
from trustscout.app import create_app
from trustscout.settings import Settings

QUIZ = {"gear_cost": "Three minutes", "who_decides": "You"}
STEPS, QUESTIONS = "/api/v1/session/steps", "/api/v1/session/questions"


@pytest.fixture(scope="module")
def clients(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TestClient, TestClient]]:
    with fresh_database("sqlite", tmp_path_factory.mktemp("lean")) as url:
        load_config(url)
        settings = Settings(database_url=url, env="test")
        lean = create_app(settings)
        mp = pytest.MonkeyPatch()
        mp.setattr(app_module, "lean_routes", lambda routes: [])
        plain = create_app(settings)
        mp.undo()
        assert len(lean.router.routes) == len(plain.router.routes) + 2
        with TestClient(lean) as a, TestClient(plain) as b:
            yield a, b


def _arrive(c: TestClient) -> tuple[dict[str, str], dict[str, Any]]:
    r = c.post("/api/v1/sessions", json={"study": "demo", "params": {}, "screen": {"width": 1440, "height": 900}})
    assert r.status_code == 200
    return {"Authorization": f"Bearer {r.json()['token']}"}, r.json()["step"]


def _cases(headers: dict[str, str], seq: int) -> list[tuple[str, dict[str, Any]]]:
    json_h = {**headers, "Content-Type": "application/json"}
    return [
        (STEPS, {"content": b'{"seq": 1, "kind": "eligibility", "payload": {"x": NaN}}', "headers": json_h}),
        (STEPS, {"content": b'{"seq": ', "headers": json_h}),
        (STEPS, {"content": b'{"seq": 1, "kind": "a\\u0000"}', "headers": json_h}),
        (STEPS, {"content": b"[1, 2]", "headers": json_h}),
        (STEPS, {"json": {"seq": "1", "kind": "eligibility", "payload": {}}, "headers": headers}),
        (STEPS, {"json": {"seq": seq, "kind": "eligibility", "payload": {}, "extra": 1}, "headers": headers}),
        (STEPS, {"json": {"seq": seq, "kind": "", "payload": {}}, "headers": headers}),
        (STEPS, {"json": {"seq": seq, "kind": "eligibility", "payload": {}}}),
        (STEPS, {"json": {"seq": seq, "kind": "eligibility", "payload": {}}, "headers": {"Authorization": "Basic x"}}),
        (STEPS, {"json": {"seq": seq, "kind": "eligibility", "payload": {}},
                 "headers": {"Authorization": "Bearer " + "x" * 201}}),
        (STEPS, {"json": {"seq": seq, "kind": "eligibility", "payload": {}},
                 "headers": {"Authorization": "Bearer not-a-session"}}),
        (STEPS, {"content": b'{"seq": 1, "kind": "eligibility", "payload": {}}',
                 "headers": {**headers, "Content-Type": "text/plain"}}),
        (STEPS, {"json": {"seq": seq + 5, "kind": "eligibility", "payload": {}}, "headers": headers}),
        (STEPS, {"json": {"seq": seq, "kind": "encounter", "payload": {}}, "headers": headers}),
        (STEPS, {"json": {"seq": seq, "kind": "eligibility", "payload": {"screen": "big"}}, "headers": headers}),
        (STEPS, {"content": b'{"seq": 1, "kind": "x", "payload": {"a": "' + b"y" * 1_100_000 + b'"}}',
                 "headers": json_h}),
        (QUESTIONS, {"json": {"seq": seq, "question": "S"}, "headers": headers}),
        (QUESTIONS, {"json": {"seq": seq, "question": ""}, "headers": headers}),
        (QUESTIONS, {"json": {"seq": seq, "question": "S", "client_time": "now"}, "headers": headers}),
        (QUESTIONS, {"content": b"{", "headers": json_h}),
        (QUESTIONS, {"json": {"seq": seq, "question": "S"}}),
    ]


def test_every_refusal_is_the_fastapi_routes_own(clients: tuple[TestClient, TestClient]) -> None:
    lean, plain = clients
    headers, step = _arrive(lean)
    for path, kwargs in _cases(headers, step["seq"]):
        a, b = lean.post(path, **kwargs), plain.post(path, **kwargs)
        assert a.status_code >= 400, (path, kwargs.get("json"))
        assert (a.status_code, a.json()) == (b.status_code, b.json()), (path, kwargs.get("json"))


def test_a_step_taken_through_the_lean_route_is_replayed_byte_for_byte_by_the_other(
        clients: tuple[TestClient, TestClient]) -> None:
    lean, plain = clients
    for _ in range(4):  # a participant in a condition whose robot answers questions
        p = Player(lean, quiz_answers=QUIZ)
        p.arrive()
        p.play(follow, until=lambda s: s["kind"] == "completion" or (s["kind"] == "encounter" and s["on_demand"]))
        if p.step["kind"] == "encounter":
            break
    step = p.step
    assert step["kind"] == "encounter"
    ask = {"seq": step["seq"], "question": step["on_demand"][0]["id"]}
    answer = lean.post(QUESTIONS, json=ask, headers=p.headers)
    assert answer.status_code == 200 and answer.json()["answer"]
    assert plain.post(QUESTIONS, json=ask, headers=p.headers).json() == answer.json()
    body = {"seq": step["seq"], "kind": "encounter", "payload": p.payload(step, follow)}
    first = lean.post(STEPS, json=body, headers=p.headers)
    assert first.status_code == 200, first.text
    assert first.json()["step"]["kind"] == "outcome" and first.json()["step"]["seq"] == step["seq"] + 1
    again = plain.post(STEPS, json=body, headers=p.headers)  # a retry answered from the step log
    assert again.status_code == 200 and again.content == first.content
    assert lean.get("/api/v1/session", headers=p.headers).json()["step"] == first.json()["step"]
