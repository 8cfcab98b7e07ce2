"""The load benchmark's lean HTTP/1.1 client against real sockets on 127.0.0.1.

``Stub`` is a tiny asyncio server whose behaviour each test scripts (answer, hang, close the
connection, send a chunked body …); it counts the connections it accepted and the requests
it read, so keep-alive reuse and the retry of a request on a stale connection can be checked
exactly.  The last test drives real bots through a real ``trustscout serve``.
"""

from __future__ import annotations

import asyncio
import json
import socket
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.support.databases import DEMO, fresh_database, load_config
from tests.support.server import serving
from trustscout.sim.answers import AnswerKey
from trustscout.sim.driver import RunSpec, run_bots
from trustscout.sim.server import local_preview
from trustscout.sim.wire import LeanClient
from trustscout.study.config import load_file


@dataclass
class Req:
    conn: int  # which accepted connection (0, 1, …) it arrived on
    method: str
    path: str
    headers: dict[str, str]  # lower-cased names
    body: bytes


def reply(status: int = 200, body: Any = None, headers: dict[str, str] | None = None) -> bytes:
    """A Content-Length framed response; ``body`` is JSON-encoded (UTF-8, not ASCII-escaped)."""
    content = b"" if body is None else json.dumps(body, ensure_ascii=False).encode()
    lines = [f"HTTP/1.1 {status} Whatever", f"Content-Length: {len(content)}"]
    if body is not None:
        lines.append("Content-Type: application/json")
    lines += [f"{k}: {v}" for k, v in (headers or {}).items()]
    return ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1") + content


def echo(req: Req) -> bytes:
    return reply(200, {"path": req.path, "conn": req.conn,
                       "json": json.loads(req.body) if req.body else None})


# what the stub does with a request: bytes to send, or one of these
HANG, DROP = "hang", "drop"
Action = bytes | str | tuple[bytes, str]  # (bytes, DROP): answer, then close the connection


@dataclass
class Stub:
    policy: Callable[[Req], Action] = echo
    close_on_accept: bool = False
    connections: int = 0
    requests: list[Req] = field(default_factory=list)

    async def __aenter__(self) -> Stub:
        self._server = await asyncio.start_server(self._serve, "127.0.0.1", 0)
        self.port = self._server.sockets[0].getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}"
        self._tasks: set[asyncio.Task[None]] = set()
        return self

    async def __aexit__(self, *exc: object) -> None:
        for task in self._tasks:
            task.cancel()
        self._server.close()
        await asyncio.gather(*self._tasks, return_exceptions=True)

    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        assert task is not None
        self._tasks.add(task)
        conn = self.connections
        self.connections += 1
        try:
            if self.close_on_accept:
                return
            while True:
                try:
                    head = await reader.readuntil(b"\r\n\r\n")
                except (asyncio.IncompleteReadError, ConnectionError):
                    return
                first, *lines = head[:-4].decode("latin-1").split("\r\n")
                method, path, _ = first.split(" ")
                headers = {}
                for line in lines:
                    name, _, value = line.partition(":")
                    headers[name.strip().lower()] = value.strip()
                body = await reader.readexactly(int(headers.get("content-length", "0")))
                req = Req(conn, method, path, headers, body)
                self.requests.append(req)
                action = self.policy(req)
                if action == HANG:
                    await asyncio.sleep(3600)
                if action == DROP:
                    return
                data, after = action if isinstance(action, tuple) else (action, "")
                assert isinstance(data, bytes)
                writer.write(data)
                await writer.drain()
                if after == DROP:
                    return
        finally:
            writer.close()
            self._tasks.discard(task)


def run(coro: Callable[[], Awaitable[Any]]) -> Any:
    return asyncio.run(coro())  # type: ignore[arg-type]


def test_a_json_post_arrives_intact_and_the_response_reads_like_httpx() -> None:
    payload = {"seq": 3, "kind": "survey", "payload": {"answers": {"trust": 5}, "note": "ça va"}}

    def policy(req: Req) -> bytes:
        return reply(429, {"got": json.loads(req.body), "word": "déjà"}, {"Retry-After": "7"})

    async def go() -> None:
        async with Stub(policy) as srv, LeanClient(srv.url + "/base/") as client:
            resp = await client.request("POST", "/api/v1/sessions/step", json=payload,
                                        headers={"Authorization": "Bearer tok", "X-Run": "r1"})
            (req,) = srv.requests
            assert (req.method, req.path) == ("POST", "/base/api/v1/sessions/step")
            assert req.headers["content-length"] == str(len(req.body))
            assert req.headers["content-type"] == "application/json"
            assert req.headers["authorization"] == "Bearer tok"
            assert req.headers["x-run"] == "r1"
            assert req.headers["host"] == f"127.0.0.1:{srv.port}"
            assert json.loads(req.body) == payload

            assert resp.status_code == 429
            assert resp.json() == {"got": payload, "word": "déjà"}
            assert "déjà" in resp.text
            assert resp.headers.get("Retry-After") == "7"
            assert resp.headers["retry-after"] == "7"
            assert resp.headers.get("X-Missing", "none") == "none"

    run(go)


def test_a_request_without_json_sends_an_empty_body_and_no_content_type() -> None:
    async def go() -> None:
        async with Stub() as srv, LeanClient(srv.url) as client:
            resp = await client.request("GET", "/api/v1/health")
            (req,) = srv.requests
            assert (req.method, req.path, req.body) == ("GET", "/api/v1/health", b"")
            assert req.headers["content-length"] == "0"
            assert "content-type" not in req.headers
            assert resp.json() == {"path": "/api/v1/health", "conn": 0, "json": None}

    run(go)


def test_sequential_requests_reuse_one_connection() -> None:
    async def go() -> None:
        async with Stub() as srv, LeanClient(srv.url) as client:
            for i in range(3):
                resp = await client.request("POST", f"/n/{i}", json={"i": i})
                assert resp.json() == {"path": f"/n/{i}", "conn": 0, "json": {"i": i}}
            assert srv.connections == 1
            assert len(srv.requests) == 3

    run(go)


def test_a_connection_the_server_closed_after_answering_is_not_a_failed_request() -> None:
    # the server answers (without Connection: close) and hangs up, as on its keep-alive timeout
    async def go() -> None:
        async with Stub(lambda req: (echo(req), DROP)) as srv, LeanClient(srv.url) as client:
            first = await client.request("POST", "/a", json={"n": 1})
            second = await client.request("POST", "/b", json={"n": 2})
            assert first.json()["conn"] == 0
            assert second.json() == {"path": "/b", "conn": 1, "json": {"n": 2}}
            assert [(r.conn, r.path) for r in srv.requests] == [(0, "/a"), (1, "/b")]

    run(go)


def test_a_request_lost_on_a_reused_connection_is_retried_once_on_a_new_one() -> None:
    # the race the retry exists for: the kept-alive socket looks fine, the request goes out,
    # and the server closes it without a response; the bot must see a plain success
    def policy(req: Req) -> Action:
        return DROP if req.conn == 0 and req.path == "/b" else echo(req)

    async def go() -> None:
        async with Stub(policy) as srv, LeanClient(srv.url) as client:
            await client.request("POST", "/a", json={"n": 1})
            resp = await client.request("POST", "/b", json={"n": 2})
            assert resp.status_code == 200
            assert resp.json() == {"path": "/b", "conn": 1, "json": {"n": 2}}
            answered = [(r.conn, r.path) for r in srv.requests if r.conn == 1]
            assert answered == [(1, "/b")]  # sent once to the connection that answered
            assert srv.connections == 2
            # and the new connection is the one kept for the next request
            third = await client.request("POST", "/c", json={"n": 3})
            assert third.json()["conn"] == 1

    run(go)


def test_a_connection_idle_longer_than_keepalive_is_not_reused() -> None:
    async def go() -> None:
        async with Stub() as srv, LeanClient(srv.url, keepalive=0.05) as client:
            await client.request("POST", "/a", json={})
            await client.request("POST", "/b", json={})  # at once: still warm
            assert srv.connections == 1
            await asyncio.sleep(0.1)
            resp = await client.request("POST", "/c", json={})
            assert resp.json()["conn"] == 1
            assert srv.connections == 2
            assert len(srv.requests) == 3  # nothing was sent on the stale one

    run(go)


def test_connection_close_in_a_response_is_honoured() -> None:
    # the stub itself keeps the socket open: only the client's reading of the header can
    # make it open a new one
    def policy(req: Req) -> bytes:
        if req.path == "/a":
            return reply(200, {"ok": 1}, {"Connection": "close"})
        return echo(req)

    async def go() -> None:
        async with Stub(policy) as srv, LeanClient(srv.url) as client:
            assert (await client.request("POST", "/a", json={})).json() == {"ok": 1}
            assert (await client.request("POST", "/b", json={})).json()["conn"] == 1
            assert srv.connections == 2

    run(go)


def test_a_server_that_never_answers_times_out_as_read_timeout() -> None:
    async def go() -> None:
        async with Stub(lambda req: HANG) as srv, LeanClient(srv.url, timeout=0.2) as client:
            start = time.monotonic()
            with pytest.raises(httpx.ReadTimeout):
                await client.request("POST", "/a", json={})
            assert 0.15 <= time.monotonic() - start < 0.8
            assert len(srv.requests) == 1

    run(go)


def test_a_port_nobody_listens_on_is_a_connect_error() -> None:
    # bound but not listening: the port is refused and cannot be taken by anyone else meanwhile
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]

        async def go() -> None:
            async with LeanClient(f"http://127.0.0.1:{port}", connect_timeout=0.5) as client:
                start = time.monotonic()
                with pytest.raises(httpx.ConnectError):
                    await client.request("GET", "/")
                assert time.monotonic() - start < 0.8

        run(go)


def test_a_chunked_response_is_a_read_error_not_garbage() -> None:
    chunked = (b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\nContent-Type: application/json\r\n\r\n"
               b"2\r\n{}\r\n0\r\n\r\n")

    async def go() -> None:
        async with Stub(lambda req: chunked) as srv, LeanClient(srv.url) as client:
            with pytest.raises(httpx.ReadError) as info:
                await client.request("POST", "/a", json={})
            assert isinstance(info.value, httpx.TransportError)  # what the bot retries on
            assert "chunked" in str(info.value)
            # the connection with the unread body is not pooled: the next request is on a new one
            srv.policy = echo
            assert (await client.request("POST", "/b", json={})).json()["conn"] == 1

    run(go)


def test_a_fresh_connection_closed_without_an_answer_is_a_remote_protocol_error() -> None:
    async def go() -> None:
        async with Stub(close_on_accept=True) as srv, LeanClient(srv.url) as client:
            with pytest.raises(httpx.RemoteProtocolError):
                await client.request("POST", "/a", json={"n": 1})
            assert srv.connections == 1  # not retried: it was not a reused connection

    run(go)


@pytest.mark.parametrize("url", ["https://x", "ftp://x/", "http://", "x"])
def test_anything_but_plain_http_to_a_host_is_refused(url: str) -> None:
    with pytest.raises(ValueError):
        LeanClient(url)


def test_lean_bots_complete_their_sessions_against_a_real_server(tmp_path: Path) -> None:
    with fresh_database("sqlite", tmp_path) as url:
        load_config(url)
        key = AnswerKey.from_config(load_file(DEMO))
        with serving(url, log=tmp_path / "server.log") as srv:
            spec = RunSpec(srv.url, "demo", 3, 3, seed=3, retry_for=30.0, preview=local_preview("demo"))
            records = asyncio.run(run_bots(spec, key=key, lean=True))
    assert len(records) == 3
    assert [(r.completed, r.error) for r in records] == [(True, None)] * 3
    assert all(r.encounters for r in records)
