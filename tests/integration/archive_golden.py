"""The research archive of a seeded ``trustscout simulate`` run, as one digest per file.

Regenerate the golden file (only when a change is MEANT to alter what is stored or exported):

    .venv/bin/python -m tests.integration.archive_golden --write

A seeded simulate run is deterministic in the bots' choices and answers, but the server
draws participant codes, robot seeds, assignment draws and tokens from ``secrets``; the run
here seeds those through ``tests/support/seeded_secrets`` (one bot at a time, one server
worker, so the draws come in the same order).  What still differs between two runs is the
wall clock, and only it: the columns in ``WALL_CLOCK`` (server timestamps, durations between
them, the bots' ``perf_counter`` readings) are blanked before hashing.  Every other byte of
every file (CSV as written, JSON rows re-encoded with sorted keys) is hashed as exported.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from tests.support.databases import DEMO, ROOT, fresh_database, load_config

GOLDEN = ROOT / "tests" / "data" / "archive_golden.json"
SEEDED = ROOT / "tests" / "support" / "seeded_secrets"
SIMULATE = ["--study", "demo", "--participants", "6", "--concurrency", "1", "--seed", "7",
            "--human-model", "trust", "--config", str(DEMO)]
WALL_CLOCK = frozenset({
    "started_at", "last_activity_at", "ended_at", "duration_s", "consent_at", "presented_at",
    "chosen_at", "client_rendered_at", "client_chosen_at", "server_response_ms", "client_time",
    "asked_at", "answered_at", "max_idle_s", "received_at", "client_at", "created_at",
    "outcome_done_at",
})
BLANK = "<wall-clock>"


def _csv(data: bytes) -> bytes:
    rows = list(csv.reader(io.StringIO(data.decode("utf-8"), newline="")))
    if not rows:
        return data
    header, out = rows[0], io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(header)
    for row in rows[1:]:
        w.writerow([BLANK if h in WALL_CLOCK else v for h, v in zip(header, row, strict=True)])
    return out.getvalue().encode("utf-8")


def _json(data: bytes) -> bytes:
    rows = json.loads(data)
    for row in rows:
        for key in WALL_CLOCK & row.keys():
            row[key] = BLANK
    return json.dumps(rows, sort_keys=True).encode("utf-8")


def digests(archive: bytes) -> dict[str, str]:
    """File name → SHA-256 of the file with only the wall-clock columns blanked."""
    out = {}
    with zipfile.ZipFile(io.BytesIO(archive)) as z:
        for name in z.namelist():
            data = z.read(name)
            if name.startswith("data/"):
                data = _csv(data)
            elif name.startswith("json/"):
                data = _json(data)
            out[name] = hashlib.sha256(data).hexdigest()
    return out


def seeded_archive(kind: str, tmp: Path) -> bytes:
    """Run the seeded simulate on a fresh ``kind`` database; the export archive's bytes."""
    with fresh_database(kind, tmp) as url:
        load_config(url)
        env = {**os.environ, "DATABASE_URL": url, "TRUSTSCOUT_SEEDED_SECRETS": "7",
               "PYTHONPATH": os.pathsep.join(p for p in (str(SEEDED), os.environ.get("PYTHONPATH")) if p)}
        cli = [sys.executable, "-m", "trustscout.cli"]
        done = subprocess.run([*cli, "simulate", *SIMULATE], env=env, capture_output=True, text=True,
                              timeout=600, cwd=tmp)
        assert done.returncode == 0, done.stderr[-2000:]
        out = tmp / "archive.zip"
        done = subprocess.run([*cli, "export", "demo", "--include-simulated", "--out", str(out), "--url", url],
                              env=env, capture_output=True, text=True, timeout=600, cwd=tmp)
        assert done.returncode == 0, done.stderr[-2000:]
        return out.read_bytes()


def main() -> None:
    golden = {}
    for kind in ("sqlite", "postgres"):
        with tempfile.TemporaryDirectory() as tmp:
            golden[kind] = digests(seeded_archive(kind, Path(tmp)))
    GOLDEN.write_text(json.dumps({"command": "python -m tests.integration.archive_golden --write",
                                  "simulate": SIMULATE[:-1] + ["experiment_configs/demo.yaml"],
                                  "wall_clock_columns": sorted(WALL_CLOCK), **golden},
                                 indent=2, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN}")


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python -m tests.integration.archive_golden --write")
    main()
