"""Integration fixtures: each test module gets a real database per kind (SQLite file and
PostgreSQL database), migrated, with the demo study loaded, and a real server over it.

Tests marked by the ``kind`` parameter run on both; the PostgreSQL ones carry the
``postgres`` marker so ``make test-fast`` can leave them out.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from tests.support.databases import fresh_database, load_config
from tests.support.server import serving

DB_KINDS = [pytest.param("sqlite", id="sqlite"),
            pytest.param("postgres", id="postgres", marks=pytest.mark.postgres)]


@pytest.fixture(scope="module", params=DB_KINDS)
def db_url(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    with fresh_database(request.param, tmp_path_factory.mktemp("db")) as url:
        load_config(url)
        yield url


@pytest.fixture(scope="module")
def server(db_url: str, tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    log = Path(tmp_path_factory.mktemp("log")) / "server.log"
    with serving(db_url, log=log) as srv:
        yield srv


@pytest.fixture()
def client(server: object) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=server.url, timeout=30) as c:  # type: ignore[attr-defined]
        yield c
