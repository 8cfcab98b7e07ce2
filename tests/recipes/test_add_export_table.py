"""Recipe "Add an export table" (ARCHITECTURE.md): columns + row generator + one line.

Followed once on the live archive: a long table ``readings`` (one row per building and
sensor), its columns declared as in ``export/tables.py``, its rows generated from the
encounters as in ``export/rows.py``, and the table added to ``archive.build_tables``.
The archive then holds its CSV file and JSON twin, and the codebook and the dataset
description document its columns — all read off the one declaration.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.recipes.support import archive_member, demo, play, served
from trustscout.export import archive, rows
from trustscout.export.columns import Column, Table, col
from trustscout.export.dims import Dims
from trustscout.export.tables import PCODE, TRIAL


def readings_columns(d: Dims) -> tuple[Column, ...]:            # 1. export/tables.py
    return (
        PCODE,
        TRIAL,
        col("sensor", "string", "Sensor id.", allowed=d.sensors),
        col("reading", "string", "What the sensor read at this building."),
    )


def readings_rows(ctx: rows.Context) -> Iterator[dict[str, Any]]:  # 2. export/rows.py
    for e in rows.encounter_rows(ctx):
        for sensor in ctx.dims.sensors:
            yield {"participant_code": e["participant_code"], "trial_index": e["trial_index"],
                   "sensor": sensor, "reading": e[f"reading_{sensor}"]}


@pytest.fixture()
def readings_table(monkeypatch: pytest.MonkeyPatch) -> None:
    shipped = archive.build_tables

    def build_tables(ctx: rows.Context) -> list[Table]:            # 3. export/archive.py
        return [*shipped(ctx), Table("readings", "One row per building and sensor.",
                                     readings_columns(ctx.dims), lambda: readings_rows(ctx))]

    monkeypatch.setattr(archive, "build_tables", build_tables)


def test_a_new_table_is_written_twice_and_documented_from_one_declaration(tmp_path: Path,
                                                                         readings_table: None) -> None:
    cfg = demo("tablerecipe")
    with served(tmp_path, cfg) as (client, url):
        play(client, "tablerecipe")
        encounters, zf = archive_member(url, "tablerecipe", "encounters", tmp_path)
        new, _ = archive_member(url, "tablerecipe", "readings", tmp_path)

    sensors = list(cfg["sensors"])
    assert len(new) == len(encounters) * len(sensors) > 0
    assert list(new[0]) == ["participant_code", "trial_index", "sensor", "reading"]
    by_building = {(e["participant_code"], e["trial_index"]): e for e in encounters}
    for r in new:
        assert r["reading"] == by_building[(r["participant_code"], r["trial_index"])][f"reading_{r['sensor']}"]

    names = zf.namelist()
    twin = next(n for n in names if n.startswith("json/") and "table-readings" in n)
    assert len(json.loads(zf.read(twin))) == len(new)
    codebook = list(csv.DictReader(io.StringIO(zf.read("codebook.csv").decode("utf-8"))))
    documented = {c["column"]: c for c in codebook if c["table"] == "readings"}
    assert list(documented) == ["participant_code", "trial_index", "sensor", "reading"]
    assert documented["sensor"]["allowed_values"] == "|".join(sensors)
    measured = json.loads(zf.read("dataset_description.json"))["variableMeasured"]
    assert any("[readings] Sensor id." in v["description"] for v in measured)
