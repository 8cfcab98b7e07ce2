"""JSON for the database's JSON columns and the API's bodies, written by orjson.

Why: each step writes the participant's next step twice (the session's current step and
the step log's stored response) and an encounter's assessment, and the stdlib encoder was
a visible share of a request's CPU.  Options match what the stdlib accepted here: numpy
scalars (the robot's numbers) and non-string keys are written, not refused; a value orjson
cannot write exactly (an integer beyond 64 bits, as in a random generator's state) goes to
the stdlib encoder instead.  Reading stays with the stdlib: orjson would turn such an
integer into a float without a word.  Digests do not use this: ``domain.canonical`` keeps
its own byte-stable encoding.

Request bodies are read strictly (``loads_request``): orjson refuses ``NaN``/``Infinity``,
lone surrogates, numbers beyond a double and nesting deeper than 1,024, none of which a
browser's ``JSON.stringify`` writes; a string holding NUL (``\\u0000``, which PostgreSQL
cannot store in text or JSONB) is refused as well.  A refusal is a ``json.JSONDecodeError``,
which FastAPI answers with 422.
"""

from __future__ import annotations

import json
from typing import Any

import orjson

OPTIONS = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS


def dumps_bytes(value: Any) -> bytes:
    try:
        return orjson.dumps(value, option=OPTIONS)
    except TypeError:
        return json.dumps(value, ensure_ascii=False, separators=(",", ":")).encode("utf-8")


def dumps(value: Any) -> str:
    return dumps_bytes(value).decode("utf-8")


loads = json.loads

_NUL_ESCAPE = b"\\u0000"


def loads_request(body: bytes) -> Any:
    """A request body's JSON, refusing what the database or the digests cannot hold."""
    value = orjson.loads(body)
    if _NUL_ESCAPE in body and _has_nul(value):  # the walk runs only when the escape is there
        text = body.decode("utf-8", "replace")
        raise json.JSONDecodeError("strings may not contain the NUL character (\\u0000)",
                                   text, text.find("\\u0000"))
    return value


def _has_nul(value: Any) -> bool:
    stack = [value]  # iterative: orjson allows nesting deeper than Python's recursion limit
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            if "\x00" in item:
                return True
        elif isinstance(item, dict):
            stack.extend(item.keys())
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return False
