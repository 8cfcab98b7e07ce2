"""``trustscout export SLUG --out FILE.zip`` (the research archive, pseudonymous) and
``trustscout payments SLUG --out FILE.csv`` (identified, kept apart)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from trustscout.cli.common import CommandError


def register(sub: Any) -> None:
    e = sub.add_parser("export", help="Write a study's research archive (Psych-DS zip).")
    e.add_argument("slug")
    e.add_argument("--out", required=True, help="The .zip file to write.")
    e.add_argument("--include-simulated", action="store_true", help="Also simulated participants.")
    e.add_argument("--include-test", action="store_true", help="Also researchers' test sessions.")
    e.add_argument("--url", help="Database URL (default: DATABASE_URL or var/trustscout.db).")
    e.set_defaults(func=export)
    p = sub.add_parser("payments", help="Write Prolific bulk-bonus lines and the approve / screen-out / return lists.")
    p.add_argument("slug")
    p.add_argument("--out", required=True, help="FILE.csv for the bonus lines; FILE.approve.txt, FILE.screen_out.txt and FILE.return.txt beside it.")
    p.add_argument("--url")
    p.set_defaults(func=payments)


def _db(args: argparse.Namespace) -> Any:
    from trustscout.settings import Settings
    from trustscout.store.database import Database

    return Database(args.url or Settings().database_url)


def _out(path: str, suffix: str) -> Path:
    out = Path(path)
    if out.suffix.lower() != suffix:
        raise CommandError(f"--out must end in {suffix}")
    if not out.parent.is_dir():
        raise CommandError(f"folder {out.parent} does not exist")
    return out


def export(args: argparse.Namespace) -> int:
    from trustscout.export.archive import Options, UnknownStudy, write_archive

    out = _out(args.out, ".zip")
    db = _db(args)
    try:
        n = write_archive(db, args.slug, out, Options(args.include_simulated, args.include_test))
    except UnknownStudy as exc:
        raise CommandError(str(exc)) from None
    finally:
        db.dispose()
    print(f"wrote {out} ({n:,} bytes)")
    return 0


def payments(args: argparse.Namespace) -> int:
    from trustscout.export.payments import write_payments
    from trustscout.services.errors import NotFound

    out = _out(args.out, ".csv")
    db = _db(args)
    try:
        paths = write_payments(db, args.slug, out)
    except NotFound as exc:
        raise CommandError(str(exc)) from None
    finally:
        db.dispose()
    for name, path in paths.items():
        lines = sum(1 for _ in path.open(encoding="utf-8"))
        print(f"{name}: {path} ({lines} line{'s' if lines != 1 else ''})")
    return 0
