"""``trustscout researcher create|grant|revoke|roles|admin``: console accounts and who may see
which study.

``create EMAIL`` prompts for the password (or reads it from stdin when stdin is not a
terminal: ``echo "$PW" | trustscout researcher create a@b.c``).  The first account on a
database, and any created with ``--admin``, is a site admin: it sees and manages every
study.  ``grant EMAIL SLUG ROLE`` gives a role (owner, analyst, viewer) in one study.
"""

from __future__ import annotations

import argparse
import getpass
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from trustscout.cli.common import CommandError

ROLES = ("owner", "analyst", "viewer")


def register(sub: Any) -> None:
    p = sub.add_parser("researcher", help="Console accounts and study roles.")
    rs = p.add_subparsers(dest="researcher_command", required=True, metavar="ACTION")
    c = rs.add_parser("create", help="Create a researcher account for the console.")
    c.add_argument("email")
    c.add_argument("--admin", action="store_true",
                   help="Site admin: sees and manages every study (the first account always is).")
    c.set_defaults(func=create)
    g = rs.add_parser("grant", help="Give a researcher a role in a study (replaces their current role).")
    g.add_argument("email")
    g.add_argument("slug")
    g.add_argument("role", help="owner (everything), analyst (read and export) or viewer (live monitor only)")
    g.set_defaults(func=grant)
    r = rs.add_parser("revoke", help="Remove a researcher's role in a study.")
    r.add_argument("email")
    r.add_argument("slug")
    r.set_defaults(func=revoke)
    ls = rs.add_parser("roles", help="List every role in every study (or in one).")
    ls.add_argument("slug", nargs="?")
    ls.set_defaults(func=roles)
    a = rs.add_parser("admin", help="Make a researcher site admin (or, with --remove, no longer).")
    a.add_argument("email")
    a.add_argument("--remove", action="store_true")
    a.set_defaults(func=admin)
    for parser in (c, g, r, ls, a):
        parser.add_argument("--url", help="Database URL (default: DATABASE_URL or var/trustscout.db).")


def _password() -> str:
    if not sys.stdin.isatty():
        return sys.stdin.readline().rstrip("\r\n")
    first = getpass.getpass("Password: ")
    if first != getpass.getpass("Repeat the password: "):
        raise CommandError("the two passwords differ")
    return first


@contextmanager
def _database(args: argparse.Namespace) -> Iterator[Any]:
    """The database, with service errors turned into one-line command errors."""
    from trustscout.services.errors import Invalid, NotFound
    from trustscout.settings import Settings
    from trustscout.store.database import Database

    db = Database(args.url or Settings().database_url)
    try:
        yield db
    except Invalid as exc:
        raise CommandError("; ".join(m for _, m in exc.problems)) from None
    except NotFound as exc:
        raise CommandError(str(exc)) from None
    finally:
        db.dispose()


def create(args: argparse.Namespace) -> int:
    from trustscout.services import access, researchers

    password = _password()
    with _database(args) as db:
        rid = researchers.create(db, args.email, password, admin=args.admin)
        is_admin = access.is_admin(db, rid)
    note = " as site admin (sees and manages every study)" if is_admin else \
        "; it sees no study until one of the study's owners gives it a role " \
        "(trustscout researcher grant EMAIL SLUG ROLE)"
    print(f"researcher {args.email} created{note}; log in at /console/login")
    return 0


def _role(value: str) -> str:
    role = value.strip().lower()
    if role not in ROLES:
        raise CommandError(f"unknown role {value!r}; roles: {', '.join(ROLES)}")
    return role


def grant(args: argparse.Namespace) -> int:
    from trustscout.services import access

    role = _role(args.role)
    with _database(args) as db:
        previous = access.grant(db, args.email, args.slug, role)
    change = "already" if previous == role else f"now (was {previous})" if previous else "now"
    print(f"{args.email} is {change} {role} of study {args.slug!r}")
    return 0


def revoke(args: argparse.Namespace) -> int:
    from trustscout.services import access

    with _database(args) as db:
        previous = access.revoke(db, args.email, args.slug)
    print(f"{args.email} is no longer {previous} of study {args.slug!r}")
    return 0


def roles(args: argparse.Namespace) -> int:
    from trustscout.services import access

    show: Callable[[str], bool] = (lambda slug: slug == args.slug) if args.slug else (lambda slug: True)
    with _database(args) as db:
        if args.slug:
            access.members(db, args.slug)  # an unknown study is an error, not an empty list
        rows = [r for r in access.all_grants(db) if show(r[0])]
        admins = access.admins(db)
    for slug, email, role in rows:
        print(f"{slug}\t{role}\t{email}")
    if not rows:
        print("no roles granted" + (f" in study {args.slug!r}" if args.slug else ""))
    print("site admins (every study): " + (", ".join(admins) or "none"))
    return 0


def admin(args: argparse.Namespace) -> int:
    from trustscout.services import access

    with _database(args) as db:
        access.set_admin(db, args.email, not args.remove)
    print(f"{args.email} is {'no longer' if args.remove else 'now'} a site admin")
    return 0
