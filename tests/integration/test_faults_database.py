"""A lost database connection (cut in a TCP proxy in front of PostgreSQL) is a 503 with a
retry hint, and the very same request succeeds once the connection is back."""

from __future__ import annotations

from pathlib import Path

import httpx
import pytest
from sqlalchemy.engine import make_url

from tests.integration.tcp_proxy import TcpProxy
from tests.support.databases import fresh_database, load_config
from tests.support.driver import Player
from tests.support.server import serving

pytestmark = pytest.mark.postgres


def test_a_cut_database_connection_gives_503_with_retry_after_then_recovers(tmp_path: Path) -> None:
    with fresh_database("postgres", tmp_path) as url:
        load_config(url)
        real = make_url(url)
        with TcpProxy(real.host or "127.0.0.1", real.port or 5432) as proxy:
            via_proxy = real.set(port=proxy.port).render_as_string(hide_password=False)
            with serving(via_proxy, log=tmp_path / "server.log") as srv, \
                    httpx.Client(base_url=srv.url, timeout=30) as client:
                p = Player(client, "demo", {"label": "cut"})
                p.arrive()
                for _ in range(4):
                    p.advance()
                step = p.step
                payload = p.payload(step, lambda s: "gear")

                proxy.cut()
                for request in (lambda: client.get("/api/v1/session", headers=p.headers),
                                lambda: p.submit(payload, step),
                                lambda: client.get("/api/v1/health")):
                    r = request()
                    assert r.status_code == 503
                    assert r.json()["detail"] == "the database is unavailable; retry shortly"
                    assert int(r.headers["Retry-After"]) >= 1

                proxy.restore()
                r = p.submit(payload, step)  # the same request, unchanged
                assert r.status_code == 200, r.text
                assert r.json()["step"]["seq"] == step["seq"] + 1
                p.step = r.json()["step"]
                assert p.play()["kind"] == "completion"
