"""``trustscout study load|versions|activate``: studies in the database."""

from __future__ import annotations

import argparse
from typing import Any

from trustscout.cli.common import CommandError


def register(ss: Any) -> None:
    ld = ss.add_parser("load", help="Store a config as a new version (no new version if unchanged).")
    ld.add_argument("file")
    ld.add_argument("--activate", action="store_true", help="Make it the version new participants get.")
    ld.add_argument("--owner", metavar="EMAIL",
                    help="This researcher becomes an owner of the study (without it only site admins see it).")
    ld.set_defaults(func=load)
    vs = ss.add_parser("versions", help="List a study's stored versions.")
    vs.add_argument("slug")
    vs.set_defaults(func=versions)
    ac = ss.add_parser("activate", help="Activate a stored version (default: the latest).")
    ac.add_argument("slug")
    ac.add_argument("--version", type=int)
    ac.set_defaults(func=activate)


def _db() -> Any:
    from trustscout.settings import Settings
    from trustscout.store.database import Database

    return Database(Settings().database_url)


def load(args: argparse.Namespace) -> int:
    from trustscout.services import studies
    from trustscout.services.errors import Invalid
    from trustscout.study.config.loader import read_text

    text = read_text(args.file)  # 2 MB of UTF-8, or a ConfigError naming the file
    db = _db()
    try:
        r = studies.load(db, text, args.file, activate=args.activate, owner=args.owner)
    except Invalid as exc:
        raise CommandError("; ".join(m for _, m in exc.problems) + "; nothing was stored") from None
    finally:
        db.dispose()
    what = "stored as new version" if r.created else "unchanged: already version"
    print(f"study {r.slug!r}: {what} {r.number} ({r.content_hash[:12]})"
          + ("; active" if r.active else "") + (f"; owner {args.owner}" if args.owner else ""))
    return 0


def versions(args: argparse.Namespace) -> int:
    from trustscout.services import studies
    from trustscout.services.errors import NotFound

    db = _db()
    try:
        rows = studies.versions(db, args.slug)
    except NotFound as exc:
        raise CommandError(str(exc)) from None
    finally:
        db.dispose()
    for v in rows:
        print(f"{v['number']:>3}  {v['content_hash'][:12]}  {v['created_at'][:19]}  "
              f"{'active  ' if v['active'] else '        '}{v['source']}")
    return 0


def activate(args: argparse.Namespace) -> int:
    from trustscout.services import studies
    from trustscout.services.errors import NotFound

    db = _db()
    try:
        n = studies.activate(db, args.slug, args.version)
    except NotFound as exc:
        raise CommandError(str(exc)) from None
    finally:
        db.dispose()
    print(f"study {args.slug!r}: version {n} is active")
    return 0
