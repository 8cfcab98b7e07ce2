"""Errors a service raises for the edges to translate (404, 409, 422)."""

from __future__ import annotations

from collections.abc import Sequence

from trustscout.errors import NotFound as NotFound  # defined below export, which raises it too
from trustscout.errors import ServiceError


class Conflict(ServiceError):
    def __init__(self, detail: str, expected_seq: int | None = None) -> None:
        super().__init__(detail)
        self.detail = detail
        self.expected_seq = expected_seq


class Invalid(ServiceError):
    """Malformed input: ``problems`` are ``(field path, message)`` pairs."""

    def __init__(self, problems: Sequence[tuple[tuple[str | int, ...], str]]) -> None:
        self.problems = list(problems)
        super().__init__("; ".join(f"{'.'.join(map(str, loc))}: {m}" for loc, m in self.problems))
