"""The archive of a seeded simulate run is the same, file for file, as the golden digests
generated before the participant hot path was rewritten (see archive_golden.py): nothing the
server stores or exports changed, only wall-clock readings may differ."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.integration.archive_golden import GOLDEN, digests, seeded_archive

KINDS = [pytest.param("sqlite", id="sqlite"),
         pytest.param("postgres", id="postgres", marks=pytest.mark.postgres)]


@pytest.mark.parametrize("kind", KINDS)
def test_a_seeded_simulate_run_exports_the_golden_archive(kind: str, tmp_path: Path) -> None:
    golden = json.loads(GOLDEN.read_text())[kind]
    got = digests(seeded_archive(kind, tmp_path))
    assert sorted(got) == sorted(golden)
    changed = sorted(name for name in golden if got[name] != golden[name])
    assert changed == []
