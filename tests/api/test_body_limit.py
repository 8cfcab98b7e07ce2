"""The body limit at the ASGI level: the limit itself passes; one byte more is a JSON 413,
whether the length is declared, streamed in chunks or the stream outruns its declaration."""

from __future__ import annotations

import asyncio
import json
from typing import Any

from trustscout.api.body_limit import BodyLimit

LIMIT = 1000


async def _echo(scope: Any, receive: Any, send: Any) -> None:
    """Reads the whole body (as FastAPI does) and answers its length."""
    size = 0
    while True:
        message = await receive()
        size += len(message.get("body", b""))
        if not message.get("more_body"):
            break
    await send({"type": "http.response.start", "status": 200, "headers": []})
    await send({"type": "http.response.body", "body": str(size).encode()})


def _call(chunks: list[bytes], declared: int | None) -> tuple[int, bytes]:
    headers = [(b"content-length", str(declared).encode())] if declared is not None else []
    scope = {"type": "http", "method": "POST", "path": "/", "headers": headers}
    incoming = [{"type": "http.request", "body": c, "more_body": i < len(chunks) - 1} for i, c in enumerate(chunks)]
    sent: list[dict[str, Any]] = []

    async def receive() -> dict[str, Any]:
        return incoming.pop(0)

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    asyncio.run(BodyLimit(_echo, LIMIT)(scope, receive, send))
    return sent[0]["status"], b"".join(m.get("body", b"") for m in sent[1:])


def test_a_body_of_exactly_the_limit_is_read() -> None:
    assert _call([b"x" * LIMIT], LIMIT) == (200, b"1000")
    assert _call([b"x" * 500, b"x" * 500], None) == (200, b"1000")


def _is_413(status: int, body: bytes) -> bool:
    return status == 413 and "larger than 1000 bytes" in json.loads(body)["detail"]


def test_a_declared_length_over_the_limit_is_refused_before_reading() -> None:
    assert _is_413(*_call([b"x"], LIMIT + 1))


def test_a_chunked_body_is_cut_off_when_it_passes_the_limit() -> None:
    assert _is_413(*_call([b"x" * 600, b"x" * 600, b"x" * 600], None))


def test_a_stream_longer_than_its_declared_length_is_cut_off_too() -> None:
    assert _is_413(*_call([b"x" * 600, b"x" * 600], 10))
