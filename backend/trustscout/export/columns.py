"""What a data file holds: its columns, each with type, unit, allowed values and meaning.

The codebook, ``variableMeasured`` in ``dataset_description.json`` and the CSV header are
all read off these declarations, so a column cannot appear in a file without being
documented (the export tests check the three agree).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

ColumnType = Literal["string", "integer", "number", "boolean", "datetime", "json"]
Row = Mapping[str, Any]


@dataclass(frozen=True)
class Column:
    name: str
    type: ColumnType
    meaning: str
    unit: str = ""
    allowed: tuple[str, ...] = ()

    def codebook_row(self, table: str) -> dict[str, str]:
        return {
            "table": table,
            "column": self.name,
            "type": self.type,
            "unit": self.unit,
            "allowed_values": "|".join(self.allowed),
            "meaning": self.meaning,
        }

    def property_value(self, table: str) -> dict[str, Any]:
        """A schema.org ``PropertyValue`` for ``variableMeasured``."""
        out: dict[str, Any] = {
            "@type": "PropertyValue",
            "name": self.name,
            "description": f"[{table}] {self.meaning}",
            "propertyID": f"{table}.{self.name}",
            "additionalType": self.type,
        }
        if self.unit:
            out["unitText"] = self.unit
        if self.allowed:
            out["valueReference"] = [
                {"@type": "PropertyValue", "value": v} for v in self.allowed
            ]
        return out


@dataclass(frozen=True)
class Table:
    """A long or wide data table: its columns and a generator of its rows (dicts)."""

    name: str
    description: str
    columns: tuple[Column, ...]
    rows: Callable[[], Iterable[Row]] = field(compare=False)

    @property
    def header(self) -> list[str]:
        return [c.name for c in self.columns]

    def iter_rows(self) -> Iterator[Row]:
        yield from self.rows()


def col(name: str, type_: ColumnType, meaning: str, unit: str = "", allowed: Iterable[str] = ()) -> Column:
    return Column(name, type_, meaning, unit, tuple(allowed))


BOOL = ("true", "false")
