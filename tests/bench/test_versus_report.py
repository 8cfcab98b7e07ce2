"""The section ``bench.versus_otree`` writes into BENCHMARKS.md replaces only itself."""

from __future__ import annotations

from pathlib import Path

from bench.versus_report import HEADING, markdown, write_section

BEFORE = "# Benchmarks\n\n## Robot step\n\nfast\n\n"
AFTER = "## The participant's mission screen\n\nsmooth\n"


def _result(ts_rps: float, ot_rps: float) -> dict:
    side = {"rps": ts_rps, "choices_per_s": ts_rps / 4, "p50": 10.0, "p99": 40.0, "decision_p99": 30.0,
            "errors": 0, "cpu": {"server_ms": 3.5, "bots_ms": 0.3, "machine_busy": 0.9}}
    other = {**side, "rps": ot_rps, "choices_per_s": ot_rps / 4.3}
    return {"machine": "x86_64, 2 cores", "otree": "6.0.15", "workers": 1, "loadavg_before": (1.0, 1.0, 1.0),
            "loadavg_after": (2.0, 2.0, 2.0), "settings": {"rounds": 2, "warmup": 10, "seconds": 30},
            "levels": [{"bots": 16, "trustscout": side, "otree": other, "ratio": ts_rps / ot_rps,
                        "choices_ratio": (ts_rps / 4) / (ot_rps / 4.3)}], "wave": None}


def test_the_section_is_replaced_in_place_and_the_rest_is_kept(tmp_path: Path) -> None:
    path = tmp_path / "BENCHMARKS.md"
    path.write_text(BEFORE + AFTER)
    write_section(path, markdown(_result(300.0, 90.0)))
    first = path.read_text()
    assert first.startswith(BEFORE) and first.count(HEADING) == 1
    assert "| 16 | TrustScout | 300 |" in first and "| 16 | 3.33× |" in first
    # a second run, with the section now in the middle of the file, replaces it there
    path.write_text(first + "\n## Later\n\nkept\n")
    write_section(path, markdown(_result(500.0, 100.0)))
    second = path.read_text()
    assert second.count(HEADING) == 1
    assert "| 16 | TrustScout | 500 |" in second and "| 16 | TrustScout | 300 |" not in second
    assert second.startswith(BEFORE + AFTER)
    assert second.endswith("\n\n## Later\n\nkept\n")


def test_a_file_without_the_section_gets_it_at_the_end(tmp_path: Path) -> None:
    path = tmp_path / "BENCHMARKS.md"
    path.write_text(BEFORE + AFTER)
    write_section(path, markdown(_result(300.0, 90.0)))
    text = path.read_text()
    assert text.index(AFTER) < text.index(HEADING)
    assert text.startswith(BEFORE + AFTER)
