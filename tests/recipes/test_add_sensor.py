"""Recipe "Add a sensor" (ARCHITECTURE.md): a sensor is config, not code.

Followed once: a thermal camera added under ``sensors:`` of the demo study, nothing else.
The robot then reads it at every building, reasons with it (the exported belief is Bayes
over four sensors, recomputed here from the config's own numbers), says what it read, and
the archive and its codebook carry a column for it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.recipes.support import archive_member, demo, encounters, play, served

THERMAL = {
    "label": "thermal camera",
    "readings": ["hot", "cold"],
    "default": "cold",
    "detects": ["armed"],
    "positive": ["hot"],
    "phrases": {"hot": "my thermal camera sees people hiding", "cold": "my thermal camera sees no one hiding"},
    "table": {"armed": {"hot": 0.8, "cold": 0.2}, "otherwise": {"hot": 0.1, "cold": 0.9}},
}


def _belief(cfg: dict, readings: dict[str, str]) -> dict[str, float]:
    """b(t) ∝ prior(t) · Π_s P(reading_s | t), from the YAML's numbers."""
    weights = {}
    for t, p in cfg["prior"].items():
        for sid, sensor in cfg["sensors"].items():
            row = sensor["table"].get(t, sensor["table"]["otherwise"])
            p *= row[readings[sid]]
        weights[t] = p
    total = sum(weights.values())
    return {t: w / total for t, w in weights.items()}


def test_a_sensor_added_in_the_config_is_read_reasoned_with_reported_and_exported(tmp_path: Path) -> None:
    cfg = demo("sensorrecipe")
    cfg["sensors"]["thermal"] = THERMAL
    with served(tmp_path, cfg) as (client, url):
        history = play(client, "sensorrecipe")
        rows, zf = archive_member(url, "sensorrecipe", "encounters", tmp_path)

    real = [e for e in encounters(history) if not e["mission"].get("practice")]
    assert real
    for step in real:
        omega = next(r["text"] for r in step["report"] if r["id"] == "Omega")
        assert "thermal camera sees" in omega

    assert rows and {r["reading_thermal"] for r in rows} <= {"hot", "cold"}
    for r in rows:
        readings = {sid: r[f"reading_{sid}"] for sid in cfg["sensors"]}
        expected = _belief(cfg, readings)
        for t, p in expected.items():
            assert float(r[f"belief_{t}"]) == pytest.approx(p, abs=1e-9)

    codebook = zf.read("codebook.csv").decode("utf-8")
    assert "encounters,reading_thermal,string,,hot|cold," in codebook
