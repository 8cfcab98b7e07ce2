"""A lean HTTP/1.1 client for the load benchmark's bots.

Why not httpx here: the benchmark's bots share the two cores with the server they measure,
and httpx spends 3–8 ms of CPU per request once a thousand connections are pooled — as much
as the server itself — so the load generator, not the server, set the ceiling.  The bots need
very little of HTTP: JSON bodies to one loopback origin, ``Content-Length`` framing (which is
all uvicorn sends for these endpoints), keep-alive.  This is that and nothing more, at a few
tens of microseconds per request; ``trustscout simulate`` keeps httpx, which also speaks TLS,
redirects and chunked bodies to a deployed server.

Connections are pooled last-in-first-out, so under light load the same few stay warm, and a
connection idle longer than the server's keep-alive window is dropped rather than reused (a
reused connection the server has just closed would fail the request).  A request that fails
on a reused connection before any response byte arrived is retried once on a fresh one;
participant submissions are idempotent by seq, so a retry can never record a step twice.
"""

from __future__ import annotations

import asyncio
import time
from typing import Any
from urllib.parse import urlsplit

import httpx

from trustscout import json_codec


class Response:
    """The part of ``httpx.Response`` the bots read."""

    __slots__ = ("status_code", "headers", "content")

    def __init__(self, status_code: int, headers: dict[str, str], content: bytes) -> None:
        self.status_code = status_code
        self.headers = headers
        self.content = content

    @property
    def text(self) -> str:
        return self.content.decode("utf-8", "replace")

    def json(self) -> Any:
        return json_codec.loads(self.content)


class _Conn:
    __slots__ = ("reader", "writer", "used_at")

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        self.reader, self.writer, self.used_at = reader, writer, time.monotonic()

    def close(self) -> None:
        self.writer.close()


class LeanClient:
    """``await client.request(method, path, json=..., headers=...)`` over pooled keep-alive sockets."""

    def __init__(self, base_url: str, timeout: float = 30.0, connect_timeout: float = 5.0,
                 keepalive: float = 4.0) -> None:
        url = urlsplit(base_url)
        if url.scheme != "http" or not url.hostname:
            raise ValueError(f"LeanClient speaks plain http to one host, not {base_url!r}")
        self.host, self.port = url.hostname, url.port or 80
        self.prefix = url.path.rstrip("/")
        self.timeout, self.connect_timeout, self.keepalive = timeout, connect_timeout, keepalive
        self._idle: list[_Conn] = []
        self._host_header = f"{self.host}:{self.port}"

    async def __aenter__(self) -> LeanClient:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        while self._idle:
            self._idle.pop().close()

    async def _connect(self) -> _Conn:
        try:
            reader, writer = await asyncio.wait_for(
                asyncio.open_connection(self.host, self.port, limit=1 << 20), self.connect_timeout)
        except (TimeoutError, OSError) as exc:
            raise httpx.ConnectError(f"connect to {self._host_header}: {exc!r}") from exc
        return _Conn(reader, writer)

    def _checkout(self) -> _Conn | None:
        now = time.monotonic()
        while self._idle:
            conn = self._idle.pop()
            if now - conn.used_at < self.keepalive and not conn.reader.at_eof():
                return conn
            conn.close()
        return None

    async def request(self, method: str, path: str, json: Any = None,
                      headers: dict[str, str] | None = None) -> Response:
        body = b"" if json is None else json_codec.dumps_bytes(json)
        lines = [f"{method} {self.prefix}{path} HTTP/1.1", f"Host: {self._host_header}",
                 f"Content-Length: {len(body)}"]
        if json is not None:
            lines.append("Content-Type: application/json")
        for name, value in (headers or {}).items():
            lines.append(f"{name}: {value}")
        head = ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1")
        conn = self._checkout()
        if conn is not None:
            try:
                return await self._exchange(conn, head + body)
            except _Stale:
                pass  # the server closed the kept-alive socket first: once more, on a new one
        try:
            return await self._exchange(await self._connect(), head + body)
        except _Stale as exc:
            raise httpx.RemoteProtocolError("the server closed the connection without a response") from exc

    async def _exchange(self, conn: _Conn, data: bytes) -> Response:
        try:
            conn.writer.write(data)
            resp, keep = await asyncio.wait_for(self._read(conn.reader), self.timeout)
        except _Stale:
            conn.close()
            raise
        except TimeoutError as exc:
            conn.close()
            raise httpx.ReadTimeout(f"no response within {self.timeout:g} s") from exc
        except (OSError, asyncio.IncompleteReadError, ValueError) as exc:
            conn.close()
            raise httpx.ReadError(f"{type(exc).__name__}: {exc}") from exc
        if keep:
            conn.used_at = time.monotonic()
            self._idle.append(conn)
        else:
            conn.close()
        return resp

    @staticmethod
    async def _read(reader: asyncio.StreamReader) -> tuple[Response, bool]:
        try:
            raw = await reader.readuntil(b"\r\n\r\n")
        except (asyncio.IncompleteReadError, ConnectionResetError) as exc:
            if isinstance(exc, ConnectionResetError) or not exc.partial:
                raise _Stale() from exc
            raise
        status_line, *header_lines = raw[:-4].decode("latin-1").split("\r\n")
        status = int(status_line.split(" ", 2)[1])
        headers: dict[str, str] = {}
        for line in header_lines:
            name, _, value = line.partition(":")
            headers[name.strip().lower()] = value.strip()
        if "chunked" in headers.get("transfer-encoding", ""):
            raise ValueError("chunked responses are not supported by the lean client")
        length = int(headers.get("content-length", "0"))
        content = await reader.readexactly(length) if length else b""
        keep = headers.get("connection", "").lower() != "close"
        return Response(status, _Headers(headers), content), keep


class _Headers(dict[str, str]):
    """Case-insensitive ``get`` over lower-cased names, as the bots call ``headers.get("Retry-After")``."""

    def get(self, key: str, default: Any = None) -> Any:  # type: ignore[override]
        return super().get(key.lower(), default)

    def __getitem__(self, key: str) -> str:
        return super().__getitem__(key.lower())


class _Stale(Exception):
    """The server closed a kept-alive connection before answering."""
