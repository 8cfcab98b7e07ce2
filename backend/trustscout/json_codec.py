"""JSON for the database's JSON columns and the API's bodies, written by orjson.

Why: each step writes the participant's next step twice (the session's current step and
the step log's stored response) and an encounter's assessment, and the stdlib encoder was
a visible share of a request's CPU.  Options match what the stdlib accepted here: numpy
scalars (the robot's numbers) and non-string keys are written, not refused; a value orjson
cannot write exactly (an integer beyond 64 bits, as in a random generator's state) goes to
the stdlib encoder instead.  Reading stays with the stdlib: orjson would turn such an
integer into a float without a word.  Digests do not use this: ``domain.canonical`` keeps
its own byte-stable encoding.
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
