"""Real databases for tests: a temporary SQLite file or a uniquely named PostgreSQL database.

``fresh_database(kind, tmp_path)`` yields a migrated, empty database URL and drops it (on
PostgreSQL) afterwards; ``load_config(url, path_or_text)`` stores and activates a study.
PostgreSQL is the machine's server on 127.0.0.1:5432 (user postgres, trust auth).
"""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import psycopg

from trustscout.services import studies
from trustscout.store import migrate
from trustscout.store.database import Database

PG_ADMIN = "postgresql://postgres@127.0.0.1:5432/test"
KINDS = ("sqlite", "postgres")
ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "experiment_configs" / "demo.yaml"


@contextmanager
def postgres_database() -> Iterator[str]:
    name = f"ts_test_{uuid.uuid4().hex[:12]}"
    with psycopg.connect(PG_ADMIN, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    try:
        yield f"postgresql+psycopg://postgres@127.0.0.1:5432/{name}"
    finally:
        with psycopg.connect(PG_ADMIN, autocommit=True) as conn:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


@contextmanager
def fresh_database(kind: str, tmp_path: Path, migrated: bool = True) -> Iterator[str]:
    """A new empty database of ``kind`` ("sqlite" / "postgres"), migrated to head."""
    if kind == "sqlite":
        url = f"sqlite:///{tmp_path / f'ts_{uuid.uuid4().hex[:8]}.db'}"
        if migrated:
            migrate.upgrade(url)
        yield url
        return
    with postgres_database() as url:
        if migrated:
            migrate.upgrade(url)
        yield url


def load_config(url: str, config: Path | str = DEMO, activate: bool = True) -> studies.Loaded:
    """Store (and activate) a study config given as a path or as YAML text."""
    text = config.read_text("utf-8") if isinstance(config, Path) else config
    db = Database(url)
    try:
        return studies.load(db, text, str(config) if isinstance(config, Path) else "<test>", activate)
    finally:
        db.dispose()
