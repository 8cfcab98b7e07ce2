"""A router built with StrictJSONRoute answers NaN, a lone surrogate or NUL with 422 naming
the problem, where FastAPI's own reading let them through to the endpoint."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi import APIRouter, Body, FastAPI
from fastapi.testclient import TestClient

from trustscout.api.strict_json import StrictJSONRoute


def _client(route_class: type) -> TestClient:
    router = APIRouter(route_class=route_class)

    @router.post("/echo")
    async def echo(body: dict[str, Any] = Body()) -> dict[str, str]:
        return {"got": repr(body)}

    app = FastAPI()
    app.include_router(router)
    return TestClient(app)


@pytest.mark.parametrize(("text", "why"), [
    (b'{"x": NaN}', "expected a JSON value"), (b'{"x": "\\ud800"}', "surrogate"),
    (b'{"x": "\\u0000"}', "NUL"), (b'{"x": ' + b"1" * 400 + b"}", "infinity"),
])
def test_hostile_json_is_422_with_the_reason(text: bytes, why: str) -> None:
    r = _client(StrictJSONRoute).post("/echo", content=text, headers={"Content-Type": "application/json"})
    assert r.status_code == 422
    assert why in r.json()["detail"][0]["ctx"]["error"]


def test_honest_json_reaches_the_endpoint() -> None:
    r = _client(StrictJSONRoute).post("/echo", json={"x": [1, 2.5, "é😀", None]})
    assert r.status_code == 200 and r.json() == {"got": repr({"x": [1, 2.5, "é😀", None]})}
