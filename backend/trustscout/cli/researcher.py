"""``trustscout researcher create EMAIL``: a console account (password prompted, or read
from stdin when stdin is not a terminal: ``echo "$PW" | trustscout researcher create a@b.c``)."""

from __future__ import annotations

import argparse
import getpass
import sys
from typing import Any

from trustscout.cli.common import CommandError


def register(sub: Any) -> None:
    p = sub.add_parser("researcher", help="Console accounts.")
    rs = p.add_subparsers(dest="researcher_command", required=True, metavar="ACTION")
    c = rs.add_parser("create", help="Create a researcher account for the console.")
    c.add_argument("email")
    c.add_argument("--url", help="Database URL (default: DATABASE_URL or var/trustscout.db).")
    c.set_defaults(func=create)


def _password() -> str:
    if not sys.stdin.isatty():
        return sys.stdin.readline().rstrip("\r\n")
    first = getpass.getpass("Password: ")
    if first != getpass.getpass("Repeat the password: "):
        raise CommandError("the two passwords differ")
    return first


def create(args: argparse.Namespace) -> int:
    from trustscout.services import researchers
    from trustscout.services.errors import Invalid
    from trustscout.settings import Settings
    from trustscout.store.database import Database

    password = _password()
    db = Database(args.url or Settings().database_url)
    try:
        researchers.create(db, args.email, password)
    except Invalid as exc:
        raise CommandError("; ".join(m for _, m in exc.problems)) from None
    finally:
        db.dispose()
    print(f"researcher {args.email} created; log in at /console/login")
    return 0
