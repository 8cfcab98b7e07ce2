"""Property-based fuzzing of the participant API from its own OpenAPI schema (schemathesis).

Every generated request — valid or not, with a real participant's token on the session
endpoints — must get a non-500 answer, every error answer must carry a message (``detail``), and
every answer must match the response schema the OpenAPI document declares (the routes
return pre-serialised JSON, so FastAPI no longer checks that for them).  Runs against a real server over a real SQLite database.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import content_type_conformance, response_schema_conformance

from tests.support.databases import fresh_database, load_config
from tests.support.server import serving

EXAMPLES = 25


@pytest.fixture(scope="module")
def live(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, str]]:
    tmp = Path(tmp_path_factory.mktemp("fuzz"))
    with fresh_database("sqlite", tmp) as url:
        load_config(url)
        with serving(url, log=tmp / "server.log") as srv:
            arrival = {"study": "demo", "params": {"label": "fuzzer"}, "screen": {"width": 1440, "height": 900}}
            token = httpx.post(f"{srv.url}/api/v1/sessions", json=arrival, timeout=30).json()["token"]
            yield srv.url, token


@pytest.fixture(scope="module")
def api_schema(live: tuple[str, str]):  # type: ignore[no-untyped-def]
    url, _ = live
    return schemathesis.openapi.from_url(f"{url}/openapi.json").include(path_regex="^/api/v1/")


def _operations() -> list[tuple[str, str]]:
    """(method, path) of every participant API operation, read from the app's own schema."""
    from trustscout.app import create_app
    from trustscout.settings import Settings

    spec = create_app(Settings(database_url="sqlite://")).openapi()
    return [(m.upper(), p) for p, ops in spec["paths"].items() if p.startswith("/api/v1/") for m in ops]


def error_has_message(ctx, response, case) -> None:  # type: ignore[no-untyped-def]
    """Every 4xx/5xx answer is JSON with a non-empty ``detail``."""
    if response.status_code < 400:
        return
    try:
        body = response.json()
    except ValueError as exc:
        raise AssertionError(f"{response.status_code} without a JSON body: {response.text[:200]!r}") from exc
    detail = body.get("detail") if isinstance(body, dict) else None
    if not detail:
        raise AssertionError(f"{response.status_code} without a message: {body!r}")
    if isinstance(detail, list):
        assert all(d.get("msg") and d.get("loc") is not None for d in detail), detail


@pytest.mark.parametrize(("method", "path"), _operations())
def test_no_input_gives_a_500_and_every_error_says_why(method: str, path: str, live, api_schema) -> None:  # type: ignore[no-untyped-def]
    url, token = live
    headers = {"Authorization": f"Bearer {token}"} if path.startswith("/api/v1/session") else None
    operation = api_schema[path][method]

    @given(operation.as_strategy())
    @settings(max_examples=EXAMPLES, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    def fuzz(case) -> None:  # type: ignore[no-untyped-def]
        case.call_and_validate(base_url=url, headers=headers, checks=[not_a_server_error, error_has_message,
                                                                 response_schema_conformance, content_type_conformance])

    fuzz()
