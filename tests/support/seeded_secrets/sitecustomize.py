"""Seeded ``secrets`` for the golden-archive test (tests/integration/test_archive_golden.py).

Put this directory on ``PYTHONPATH`` with ``TRUSTSCOUT_SEEDED_SECRETS=<seed>`` and every
Python process started from there (``trustscout simulate`` and the server it starts) draws
its participant codes, robot seeds, assignment draws and tokens from ``random.Random(seed)``
instead of the OS, so a run with one bot at a time stores the same rows every time.  Only
for tests: nothing in the application imports it.
"""

from __future__ import annotations

import os
import random
import secrets

_SEED = os.environ.get("TRUSTSCOUT_SEEDED_SECRETS")

if _SEED:
    _rng = random.Random(f"seeded-secrets:{_SEED}")

    def _token_bytes(nbytes: int | None = None) -> bytes:
        return _rng.randbytes(32 if nbytes is None else nbytes)

    secrets.randbits = _rng.getrandbits
    secrets.randbelow = _rng.randrange
    secrets.choice = _rng.choice
    secrets.token_bytes = _token_bytes
    secrets.token_hex = lambda nbytes=None: _token_bytes(nbytes).hex()
    secrets.token_urlsafe = lambda nbytes=None: (
        __import__("base64").urlsafe_b64encode(_token_bytes(nbytes)).rstrip(b"=").decode("ascii"))
