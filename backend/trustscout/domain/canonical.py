"""Canonical JSON and the digest that identifies a robot state.

Canonical: sorted keys, no whitespace, floats as Python's shortest round-trip repr,
so equal states give byte-identical text and the same SHA-256 on any machine running
the pinned environment.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any


def canonical_json(value: Any) -> str:
    return json.dumps(
        value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def digest(value: Any) -> str:
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()


def copy_json(value: Any) -> Any:
    """A deep copy of JSON-shaped data (dicts, lists, scalars).

    A robot is restored from its stored state on every request; ``copy.deepcopy`` (with its
    memo and per-type dispatch) was a visible share of that, and JSON data needs neither.
    """
    if isinstance(value, dict):
        return {k: copy_json(v) for k, v in value.items()}
    if isinstance(value, list):
        return [copy_json(v) for v in value]
    if isinstance(value, tuple):
        return tuple(copy_json(v) for v in value)
    return value
