"""``trustscout serve [--host H] [--port P] [--workers N] [--access-log]``: run the web app with uvicorn."""

from __future__ import annotations

import argparse
from typing import Any

from trustscout.cli.common import CommandError

#: A participant sends a request every few seconds and may think a minute between steps;
#: uvicorn's 5 s default closed most of their connections between two steps, so nearly every
#: step paid for a new TCP connection and HTTP protocol set-up.  75 s is nginx's default.
KEEP_ALIVE_S = 75


def register(sub: Any) -> None:
    p = sub.add_parser("serve", help="Serve the participant pages, the API and the console.")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8000)
    p.add_argument("--workers", type=int, default=1, help="Worker processes (default 1).")
    p.add_argument("--log-level", default="info")
    p.add_argument("--keep-alive", type=int, default=KEEP_ALIVE_S, metavar="SECONDS",
                   help=f"How long an idle participant connection stays open (default {KEEP_ALIVE_S}).")
    p.add_argument("--access-log", action="store_true",
                   help="Log every request (off by default: a line per request costs CPU a loaded "
                        "server needs, and the reverse proxy keeps an access log in front of it).")
    p.set_defaults(func=serve)


def serve(args: argparse.Namespace) -> int:
    import uvicorn
    from pydantic import ValidationError

    from trustscout.app import create_app
    from trustscout.settings import Settings

    if args.workers < 1:
        raise CommandError("--workers must be at least 1")
    try:
        settings = Settings()
    except ValidationError as exc:
        raise CommandError("; ".join(e["msg"].removeprefix("Value error, ") for e in exc.errors())) from None
    if args.workers == 1:
        uvicorn.run(create_app(settings), host=args.host, port=args.port, log_level=args.log_level,
                    access_log=args.access_log, timeout_keep_alive=args.keep_alive)
    else:
        uvicorn.run("trustscout.app:app_from_env", factory=True, host=args.host, port=args.port,
                    workers=args.workers, log_level=args.log_level, access_log=args.access_log,
                    timeout_keep_alive=args.keep_alive)
    return 0
