"""Export benchmark: the research archive of 100 and 1,000 participants × 45 encounters.

The database (SQLite, migrated) is seeded with bulk inserts through the store's tables
(``tests/export/seeding.py``), not through HTTP.  Reported: median wall time of the export
over 3 runs, archive size, and the peak of Python memory allocated during one export
(tracemalloc, measured in a separate run because tracing slows the export down) — the
peak should stay flat from 100 to 1,000 participants because every table is streamed.
"""

from __future__ import annotations

import statistics
import tempfile
import time
import tracemalloc
from pathlib import Path

from tests.export.seeding import seed_study
from tests.support.databases import DEMO, fresh_database

from bench.timing import machine
from trustscout.export.archive import write_archive
from trustscout.store.database import Database

SIZES = (100, 1000)
ENCOUNTERS = 45
RUNS = 3


def measure(n: int, tmp: Path) -> dict[str, float]:
    with fresh_database("sqlite", tmp) as url:
        db = Database(url)
        t0 = time.perf_counter()
        seed_study(db, DEMO, n, ENCOUNTERS)
        seeded = time.perf_counter() - t0
        out = tmp / f"export-{n}.zip"
        times = []
        for _ in range(RUNS):
            t0 = time.perf_counter()
            size = write_archive(db, "demo", out)
            times.append(time.perf_counter() - t0)
        tracemalloc.start()
        write_archive(db, "demo", out)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        db.dispose()
    return {"seed_s": seeded, "median_s": statistics.median(times), "bytes": size, "peak_mb": peak / 2**20}


def main() -> None:
    print(f"export of N participants × {ENCOUNTERS} encounters, SQLite ({machine()})")
    with tempfile.TemporaryDirectory() as tmp:
        for n in SIZES:
            r = measure(n, Path(tmp))
            print(f"  N={n:>5}: median {r['median_s']:.2f} s over {RUNS} runs, archive {r['bytes'] / 2**20:.1f} MiB, "
                  f"peak Python memory {r['peak_mb']:.1f} MiB (seeding took {r['seed_s']:.1f} s)")


if __name__ == "__main__":
    main()
