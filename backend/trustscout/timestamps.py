"""Timestamps as text: ISO 8601 in UTC with a ``Z``, the one form every export file uses.

Here, below both ``store`` and ``export``, because the store's streaming reads hand back
stored timestamps already in this form (``IsoTime``) and the export's writers format the
rest (``iso``); each may import this module, neither may import the other's.
"""

from __future__ import annotations

from datetime import UTC, datetime


def iso(value: datetime) -> str:
    if value.tzinfo is None:  # SQLite hands back naive datetimes; they were written as UTC
        return value.isoformat() + "Z"
    if value.utcoffset():
        value = value.astimezone(UTC)
    return value.replace(tzinfo=None).isoformat() + "Z"


class IsoTime(str):
    """A timestamp already in ISO 8601 UTC text (read as text from the database)."""
