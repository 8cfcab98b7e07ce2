"""``trustscout replay SESSION_ID|CODE``: re-run a session's robot and compare with the record."""

from __future__ import annotations

import argparse
from typing import Any

from trustscout.cli.common import CommandError, emit_json


def register(sub: Any) -> None:
    p = sub.add_parser("replay", help="Re-run a session's robot from the stored config, seeds and choices.")
    p.add_argument("session", metavar="SESSION_ID|CODE",
                   help="A session id, or a participant code (its latest session).")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=replay)


def replay(args: argparse.Namespace) -> int:
    from trustscout.services.errors import NotFound
    from trustscout.services.replay import replay_session, resolve_session
    from trustscout.settings import Settings
    from trustscout.store.database import Database

    db = Database(Settings().database_url)
    try:
        result = replay_session(db, resolve_session(db, args.session))
    except NotFound as exc:
        raise CommandError(str(exc)) from None
    finally:
        db.dispose()
    if args.json:
        emit_json({"session": result.session_id, "encounters": result.encounters,
                   "ok": result.ok, "differences": result.differences})
    elif result.ok:
        print(f"ok: session {result.session_id}: {result.encounters} encounters replayed, no difference")
    else:
        print(f"difference in session {result.session_id}: {result.differences[0]}")
    return 0 if result.ok else 1
