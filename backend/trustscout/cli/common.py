"""Helpers shared by the sub-commands."""

from __future__ import annotations

import json
import sys
from typing import Any

from trustscout.domain.types import DomainError


class CommandError(Exception):
    """Bad input to a command: printed as one line, exit status 2."""


def emit_json(value: Any) -> None:
    json.dump(value, sys.stdout, indent=2, sort_keys=False, ensure_ascii=False)
    sys.stdout.write("\n")


def parse_readings(text: str) -> dict[str, str]:
    """``camera=false,microphone=suspicious`` → dict; the robot validates names and values."""
    out: dict[str, str] = {}
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        if "=" not in part:
            raise CommandError(f"reading {part!r} must look like sensor=value")
        key, value = (x.strip() for x in part.split("=", 1))
        if key in out:
            raise CommandError(f"sensor {key!r} is given twice")
        out[key] = value
    return out


def domain_errors() -> tuple[type[Exception], ...]:
    return (DomainError,)
