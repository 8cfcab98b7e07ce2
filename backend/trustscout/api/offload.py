"""Blocking service calls on a thread pool of our own, and their JSON responses.

Why not ``run_in_threadpool`` and ``response_model`` on the participant API: under load the
HTTP layer cost more CPU than the study engine.  anyio's per-call bookkeeping (cancel scope,
capacity limiter) and FastAPI's validate-then-serialise of each returned dict together took
about a fifth of the server's CPU per request, and a participant's step is already built by
the engine in exactly the shape the schema documents.  ``loop.run_in_executor`` hands the
call to a thread with a queue put, and orjson (``trustscout.json_codec``) writes the body in one C call.  The response
models stay on the routes for the OpenAPI document (and schemathesis checks the bodies
against them).
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar

from fastapi import Response

from trustscout.json_codec import dumps_bytes

T = TypeVar("T")

#: Threads for database work.  Fewer than PostgreSQL's pool (10 + 20 overflow) so a burst
#: queues here, where waiting is cheap, instead of timing out on a pool checkout.
THREADS = 24
#: On SQLite one thread per process: writes are serialised by the write lock anyway, and 24
#: threads queued on it spent the CPU on lock and GIL handoffs (BENCHMARKS.md, Load, fourth
#: pass); requests queue on the executor instead, in arrival order.
SQLITE_THREADS = 1
_threads = THREADS
_pool: ThreadPoolExecutor | None = None


def configure(sqlite: bool) -> None:
    """Size the pool for the app's database (called at start-up, before any request)."""
    global _threads, _pool
    wanted = SQLITE_THREADS if sqlite else THREADS
    if _pool is not None and wanted != _threads:
        _pool.shutdown(wait=False)
        _pool = None
    _threads = wanted


def _executor() -> ThreadPoolExecutor:
    global _pool
    if _pool is None:
        _pool = ThreadPoolExecutor(max_workers=_threads, thread_name_prefix="trustscout-db")
    return _pool


async def offload(fn: Callable[..., T], *args: Any) -> T:
    """``fn(*args)`` on a database thread, awaited without blocking the event loop."""
    return await asyncio.get_running_loop().run_in_executor(_executor(), fn, *args)


class JSONBytes(Response):
    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        return dumps_bytes(content)
