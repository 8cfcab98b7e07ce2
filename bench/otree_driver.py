"""A lean bot for oTree pages: raw HTTP/1.1 over asyncio streams, as lean as ``sim.wire``.

Why not httpx: on two cores the load generator shares the CPU with the server it measures,
and httpx costs 6–7 ms of CPU per request where the lean TrustScout client costs about
0.3 ms; a heavier driver on one side would measure the driver.  ``sim.wire.LeanClient``
cannot be reused as it is: oTree answers its redirects with chunked empty bodies, and its
pages take form-encoded POSTs and set cookies.  So this module holds what an oTree
participant's browser needs and no more: one keep-alive connection per participant,
``Content-Length`` and chunked framing, a cookie jar, redirects followed (each one a request
of its own, timed and counted), and the page's ``<form>``: its hidden inputs and the
choices of its radio buttons, read with regular expressions (an HTML parser in Python
would cost more than the server's own rendering).

A participant starts at the session-wide link with a label (``/join/<code>?participant_label=``,
what a Prolific link does), and on each page either chooses (the choice page: a radio value
and the hidden fields) or submits the page as it is (the results page), until a page has no
form (oTree's "no more pages" notice after the last round).
"""

from __future__ import annotations

import asyncio
import random
import re
import time
from dataclasses import dataclass, field
from urllib.parse import quote, urlencode

from trustscout.sim.bot import RequestRecord, SessionRecord, Think, no_think

CHOICE_LABEL = "POST Choice"  # a decision submission, counted as a choice
MAX_REDIRECTS = 5

_FORM = re.compile(r"<form\b([^>]*)>(.*?)</form>", re.S | re.I)
_INPUT = re.compile(r"<input\b([^>]*)>", re.I)
_ATTR = re.compile(r"""([\w-]+)\s*=\s*(?:"([^"]*)"|'([^']*)'|([^\s>]+))""")
_PAGE = re.compile(r"^/p/[^/]+/[^/]+/([^/]+)/\d+")


@dataclass
class Form:
    """What a participant's browser would submit from a page's ``<form method=post>``."""

    action: str | None  # None: the page's own URL
    hidden: dict[str, str] = field(default_factory=dict)
    radios: dict[str, list[str]] = field(default_factory=dict)


def _attrs(tag: str) -> dict[str, str]:
    return {m[1].lower(): m[2] if m[2] is not None else (m[3] if m[3] is not None else m[4])
            for m in _ATTR.finditer(tag)}


def parse_form(html: str) -> Form | None:
    """The first POST form of a page, or None when the page has none (the session is over)."""
    for m in _FORM.finditer(html):
        attrs = _attrs(m[1])
        if attrs.get("method", "get").lower() != "post":
            continue
        form = Form(action=attrs.get("action") or None)
        for tag in _INPUT.finditer(m[2]):
            a = _attrs(tag[1])
            kind, name = a.get("type", "text").lower(), a.get("name")
            if not name:
                continue
            if kind == "hidden":
                form.hidden[name] = a.get("value", "")
            elif kind == "radio":
                form.radios.setdefault(name, []).append(a.get("value", "on"))
        return form
    return None


def page_name(path: str) -> str:
    """``/p/<participant>/<app>/Choice/3`` → ``Choice``; any other path → its first segment."""
    m = _PAGE.match(path)
    return m[1] if m else "/" + path.lstrip("/").split("/", 1)[0].split("?", 1)[0]


class Reply:
    __slots__ = ("status", "headers", "body")

    def __init__(self, status: int, headers: dict[str, str], body: bytes) -> None:
        self.status, self.headers, self.body = status, headers, body


class _Stale(Exception):
    """The server closed a kept-alive connection before answering."""


class Browser:
    """One participant's keep-alive connection to one server, with its cookies."""

    def __init__(self, host: str, port: int, timeout: float = 30.0) -> None:
        self.host, self.port, self.timeout = host, port, timeout
        self.cookies: dict[str, str] = {}
        self._rw: tuple[asyncio.StreamReader, asyncio.StreamWriter] | None = None

    async def request(self, method: str, path: str, form: dict[str, str] | None = None) -> Reply:
        body = urlencode(form).encode() if form is not None else b""
        lines = [f"{method} {path} HTTP/1.1", f"Host: {self.host}:{self.port}"]
        if method != "GET":
            lines += ["Content-Type: application/x-www-form-urlencoded", f"Content-Length: {len(body)}"]
        if self.cookies:
            lines.append("Cookie: " + "; ".join(f"{k}={v}" for k, v in self.cookies.items()))
        data = ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1") + body
        if self._rw is not None:
            try:
                return await self._exchange(data)
            except _Stale:
                self.close()  # the server closed the idle socket first: once more, on a new one
        self._rw = await asyncio.wait_for(asyncio.open_connection(self.host, self.port, limit=1 << 20), 5.0)
        return await self._exchange(data)

    async def _exchange(self, data: bytes) -> Reply:
        assert self._rw is not None
        reader, writer = self._rw
        try:
            writer.write(data)
            reply, keep = await asyncio.wait_for(self._read(reader), self.timeout)
        except BaseException:
            self.close()
            raise
        for value in reply.headers.get("set-cookie", "").split("\n"):
            name, eq, rest = value.partition("=")
            if eq:
                self.cookies[name.strip()] = rest.split(";", 1)[0].strip()
        if not keep:
            self.close()
        return reply

    @staticmethod
    async def _read(reader: asyncio.StreamReader) -> tuple[Reply, bool]:
        try:
            raw = await reader.readuntil(b"\r\n\r\n")
        except (asyncio.IncompleteReadError, ConnectionResetError) as exc:
            if isinstance(exc, ConnectionResetError) or not exc.partial:
                raise _Stale() from exc
            raise
        status_line, *header_lines = raw[:-4].decode("latin-1").split("\r\n")
        headers: dict[str, str] = {}
        for line in header_lines:
            name, _, value = line.partition(":")
            key = name.strip().lower()
            headers[key] = f"{headers[key]}\n{value.strip()}" if key in headers else value.strip()
        if "chunked" in headers.get("transfer-encoding", "").lower():
            body = await _read_chunked(reader)
        else:
            length = int(headers.get("content-length", "0"))
            body = await reader.readexactly(length) if length else b""
        return Reply(int(status_line.split(" ", 2)[1]), headers, body), headers.get("connection", "").lower() != "close"

    def close(self) -> None:
        if self._rw is not None:
            self._rw[1].close()
            self._rw = None


async def _read_chunked(reader: asyncio.StreamReader) -> bytes:
    parts = []
    while True:
        size = int((await reader.readuntil(b"\r\n"))[:-2].split(b";", 1)[0], 16)
        if size == 0:
            while (await reader.readuntil(b"\r\n")) != b"\r\n":  # trailers, then the blank line
                pass
            return b"".join(parts)
        parts.append(await reader.readexactly(size))
        await reader.readexactly(2)


class OTreeBot:
    """One simulated participant through an oTree session-wide link; ``await bot.run()``."""

    def __init__(self, host: str, port: int, join_path: str, label: str, rng: random.Random,
                 think: Think = no_think) -> None:
        self.browser = Browser(host, port)
        self.start = f"{join_path}?participant_label={quote(label)}"
        self.rng, self.think = rng, think
        self.record = SessionRecord(label=label)
        #: Milliseconds from sending a choice to having the next page (the POST and its redirect).
        self.decisions: list[float] = []

    async def _get(self, method: str, path: str, form: dict[str, str] | None = None) -> tuple[str, Reply, float]:
        """The request and every redirect after it; (final path, final reply, seconds in all)."""
        label = f"{method} {page_name(path)}"
        total = 0.0
        for _ in range(MAX_REDIRECTS + 1):
            t0, wall = time.perf_counter(), time.time()
            try:
                reply = await self.browser.request(method, path, form)
            except (OSError, TimeoutError, asyncio.IncompleteReadError, ValueError, _Stale) as exc:
                self.record.requests.append(RequestRecord(label, 0, wall, time.perf_counter() - t0))
                raise BotFailed(f"{label}: {type(exc).__name__}: {exc}") from exc
            seconds = time.perf_counter() - t0
            total += seconds
            self.record.requests.append(RequestRecord(label, reply.status, wall, seconds))
            if reply.status not in (301, 302, 303, 307, 308):
                return path, reply, total
            path = reply.headers["location"]
            method, form = "GET", None
            label = f"GET {page_name(path)}"
        raise BotFailed(f"more than {MAX_REDIRECTS} redirects from {self.start}")

    async def run(self) -> SessionRecord:
        try:
            await self._play()
        except BotFailed as exc:
            self.record.error = str(exc)
        finally:
            self.browser.close()
        return self.record

    async def _play(self) -> None:
        path, reply, _ = await self._get("GET", self.start)
        while True:
            if reply.status != 200:
                raise BotFailed(f"GET {path}: HTTP {reply.status}: {reply.body[:200]!r}")
            page = page_name(path)
            form = parse_form(reply.body.decode("utf-8", "replace"))
            if form is None:  # oTree's notice after the last page
                self.record.final = "completion"
                return
            await self.think(page)
            fields = dict(form.hidden)
            for name, values in form.radios.items():
                fields[name] = self.rng.choice(values)
            target = form.action or path
            path, reply, seconds = await self._get("POST", target, fields)
            if form.radios:
                self.decisions.append(seconds * 1000)
            self.record.steps += 1


class BotFailed(RuntimeError):
    pass
