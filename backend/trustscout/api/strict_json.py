"""Routes whose JSON bodies are read strictly (``json_codec.loads_request``).

FastAPI reads a body with ``request.json()``, which is the stdlib's ``json.loads``: it
accepts ``NaN``, ``Infinity``, lone surrogates and any nesting, and those reached the
digest, the database or the recursion limit as a 500.  A router built with
``route_class=StrictJSONRoute`` hands its endpoints a request whose ``json()`` refuses them;
FastAPI turns the refusal (a ``JSONDecodeError``) into 422.  orjson is also the faster reader.
"""

from __future__ import annotations

from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import Request, Response
from fastapi.routing import APIRoute

from trustscout.json_codec import loads_request


class StrictJSONRequest(Request):
    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            self._json = loads_request(await self.body())
        return self._json


class StrictJSONRoute(APIRoute):
    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()

        async def strict(request: Request) -> Response:
            return await handler(StrictJSONRequest(request.scope, request.receive))

        return strict
