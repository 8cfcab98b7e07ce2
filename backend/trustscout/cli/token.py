"""``trustscout token STUDY``: mint a preview token for test or simulated sessions.

Run it where the server's settings are (the same ``TRUSTSCOUT_SECRET``): the token is
signed with that secret, so only whoever holds it can flag sessions ``test`` or
``simulated``.  Pass the token to ``trustscout simulate --url … --token …``, or open
``/s/STUDY?preview=TOKEN`` for a test session in the browser.
"""

from __future__ import annotations

import argparse
from typing import Any

from trustscout.cli.common import CommandError


def register(sub: Any) -> None:
    p = sub.add_parser("token", help="Mint a preview token for test or simulated sessions.",
                       description=__doc__.split("\n\n", 1)[1] if __doc__ else None)
    p.add_argument("study", help="Study slug.")
    p.add_argument("--kind", choices=("simulated", "test"), default="simulated")
    p.add_argument("--condition", help="test only: put every session in this condition.")
    p.add_argument("--hours", type=float, default=24.0, help="How long the token is valid (default 24).")
    p.set_defaults(func=token)


def token(args: argparse.Namespace) -> int:
    from trustscout.settings import Settings
    from trustscout.signing import mint_preview, server_key

    if args.condition and args.kind != "test":
        raise CommandError("--condition works with --kind test only")
    try:
        print(mint_preview(server_key(Settings()), args.study, args.kind, hours=args.hours,
                           condition=args.condition))
    except ValueError as exc:
        raise CommandError(str(exc)) from None
    return 0
