"""A ceiling on request bodies, as pure ASGI middleware: 413 with a JSON message.

Why our own and not FastAPI's ``max_body_size``: that one answers a too-long declared
``Content-Length`` in plain text after the app has answered, so a client expecting JSON
gets none.  Here a declared length over the limit is refused before the app runs, and the
bytes actually received are counted as they stream, so a chunked body, or one whose
``Content-Length`` lies, is cut off at the limit too: ``receive`` raises ``BodyTooLarge``
(an ``HTTPException``, which FastAPI's body reading passes on to the app's handler), and
should it escape a route the middleware answers itself.  No ``BaseHTTPMiddleware``: it
would buffer and cost a task per request on the participant hot path.
"""

from __future__ import annotations

from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from trustscout.json_codec import dumps_bytes


class BodyTooLarge(HTTPException):
    def __init__(self, limit: int) -> None:
        super().__init__(413, detail=too_large(limit))


def too_large(limit: int) -> str:
    return f"the request body is larger than {limit} bytes ({limit / 1_048_576:g} MiB), the most this server accepts"


class BodyLimit:
    """``max_bytes`` for every request, except the paths in ``larger`` (exact path → its own
    limit): the console's config upload takes a whole config of up to 2 MB as a form."""

    def __init__(self, app: ASGIApp, max_bytes: int, larger: dict[str, int] | None = None) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.larger = dict(larger or {})

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = self.larger.get(scope["path"], self.max_bytes)
        for name, value in scope["headers"]:
            if name == b"content-length":  # the server has checked it is a number
                if value.isdigit() and int(value) > limit:
                    await self._refuse(send, limit)
                    return
                break
        received = 0
        started = False

        async def counted() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    raise BodyTooLarge(limit)
            return message

        async def watched(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, counted, watched)
        except BodyTooLarge:
            if started:
                raise
            await self._refuse(send, limit)

    async def _refuse(self, send: Send, limit: int) -> None:
        body = dumps_bytes({"detail": too_large(limit)})
        await send({"type": "http.response.start", "status": 413,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                                (b"connection", b"close")]})
        await send({"type": "http.response.body", "body": body})
