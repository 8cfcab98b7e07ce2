"""The one CSV writer (and its JSON twin): a table's rows to UTF-8 bytes, a chunk at a time.

CSV conventions (what R's ``read.csv``/``readr`` and pandas read without options): UTF-8
without a byte-order mark, a header row, ``,`` separated, ``"`` quoted where needed,
``\\r\\n`` line ends (RFC 4180); an empty field is a missing value; booleans are
``true``/``false``; times are ISO 8601 in UTC (``Z``); nested values are JSON text.

Both files are written in one pass over the rows: each value is formatted by a function
chosen once per column from its declared type (not by inspecting every value).
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterator
from datetime import UTC, datetime
from operator import itemgetter
from typing import Any

from trustscout.export.columns import Table

#: Rows per chunk: big enough to amortise, small enough to keep memory flat.
CHUNK_ROWS = 500


class RawJSON(str):
    """JSON text as stored in the database, copied into both files without a parse."""


def iso(value: datetime) -> str:
    if value.tzinfo is None:  # SQLite hands back naive datetimes; they were written as UTC
        return value.isoformat() + "Z"
    if value.utcoffset():
        value = value.astimezone(UTC)
    return value.replace(tzinfo=None).isoformat() + "Z"


def _json_text(value: Any) -> str:
    if isinstance(value, RawJSON):
        return value
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def cell(value: Any) -> str:
    """Any value as CSV text (used where a column's type does not decide it)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, datetime):
        return iso(value)
    if isinstance(value, dict | list | tuple):
        return _json_text(value)
    return str(value)


def _bool(v: Any) -> str | None:
    return None if v is None else ("true" if v else "false")


def _json_csv(v: Any) -> str | None:
    return None if v is None else _json_text(v)


def _iso_or_text(v: Any) -> str | None:
    if v is None or isinstance(v, IsoTime):
        return v
    return iso(v)


class IsoTime(str):
    """A timestamp already in ISO 8601 UTC text (read as text from the database)."""


def _json_native(v: Any) -> Any:
    return v  # RawJSON is spliced into the row's JSON text below, unparsed


#: Per column type, the conversion for the CSV and for the JSON file; ``None`` = as it is
#: (the csv module writes None as an empty field, numbers with ``repr``).
_CSV = {"boolean": _bool, "datetime": _iso_or_text, "json": _json_csv}
_JSON = {"datetime": _iso_or_text}


def table_chunks(table: Table) -> Iterator[tuple[bytes, bytes]]:
    """(CSV bytes, JSON bytes) chunks of one pass over ``table``'s rows.

    The JSON is an array of objects, keys in column order, native types kept.
    """
    names = table.header
    csv_conv = [(i, _CSV[c.type]) for i, c in enumerate(table.columns) if c.type in _CSV]
    json_conv = [(i, _JSON[c.type]) for i, c in enumerate(table.columns) if c.type in _JSON]
    json_cols = [i for i, c in enumerate(table.columns) if c.type == "json"]
    # Stored JSON text goes into the JSON file as it is: a placeholder string is dumped in its
    # place and then replaced by the text (the NUL escapes cannot occur in real data).
    marks = {i: (f"\x00raw{i}\x00", json.dumps(f"\x00raw{i}\x00")) for i in json_cols}
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\r\n")
    writer.writerow(names)
    dumps = json.JSONEncoder(ensure_ascii=False).encode
    parts: list[str] = ["["]
    sep = "\n"
    pick = itemgetter(*names) if len(names) > 1 else (lambda row: (row[names[0]],))
    for n, row in enumerate(table.iter_rows(), start=1):
        try:
            native = list(pick(row))  # one C call for the whole row
        except KeyError:  # a row may leave a column out: it is missing
            native = [row.get(name) for name in names]
        values = list(native)
        for i, f in csv_conv:
            values[i] = f(values[i])
        writer.writerow(values)
        for i, f in json_conv:
            native[i] = f(native[i])
        raw = []
        for i in json_cols:
            v = native[i]
            if isinstance(v, RawJSON):
                native[i] = marks[i][0]
                raw.append((marks[i][1], v))
        text = dumps(dict(zip(names, native, strict=True)))
        for mark, fragment in raw:
            text = text.replace(mark, fragment, 1)
        parts.append(sep + text)
        sep = ",\n"
        if n % CHUNK_ROWS == 0:
            yield buf.getvalue().encode("utf-8"), "".join(parts).encode("utf-8")
            buf.seek(0)
            buf.truncate()
            parts = []
    parts.append("\n]\n")
    yield buf.getvalue().encode("utf-8"), "".join(parts).encode("utf-8")
