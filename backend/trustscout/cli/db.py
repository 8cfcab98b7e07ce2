"""``trustscout db upgrade|check|current``: apply the Alembic migrations to DATABASE_URL."""

from __future__ import annotations

import argparse
from typing import Any

from trustscout.cli.common import CommandError
from trustscout.settings import Settings


def register(sub: Any) -> None:
    p = sub.add_parser("db", help="Database migrations.")
    ds = p.add_subparsers(dest="db_command", required=True, metavar="ACTION")
    u = ds.add_parser("upgrade", help="Apply every migration (creates the SQLite file if needed).")
    u.add_argument("--url", help="Database URL (default: DATABASE_URL or var/trustscout.db).")
    u.set_defaults(func=upgrade)
    c = ds.add_parser("check", help="Fail if the models and the migrated schema differ.")
    c.add_argument("--url")
    c.set_defaults(func=check)
    r = ds.add_parser("current", help="Print the applied revision.")
    r.add_argument("--url")
    r.set_defaults(func=current)


def database_url(args: argparse.Namespace) -> str:
    return str(getattr(args, "url", None) or Settings().database_url)


def upgrade(args: argparse.Namespace) -> int:
    from sqlalchemy.exc import OperationalError

    from trustscout.store import migrate

    url = database_url(args)
    try:
        migrate.upgrade(url)
        print(f"database at revision {migrate.current(url)}")
    except OperationalError as exc:
        raise CommandError(f"cannot reach the database: {exc.orig}") from None
    return 0


def check(args: argparse.Namespace) -> int:
    from alembic.util.exc import CommandError as AlembicError

    from trustscout.store import migrate

    try:
        migrate.check(database_url(args))
    except AlembicError as exc:
        raise CommandError(str(exc)) from None
    print("no drift: the models match the migrations")
    return 0


def current(args: argparse.Namespace) -> int:
    from trustscout.store import migrate

    print(migrate.current(database_url(args)) or "(empty database)")
    return 0
