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
