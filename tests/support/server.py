"""A real ``trustscout serve`` process on a free 127.0.0.1 port, over a given database.

``with serving(url) as srv:`` starts it, waits for ``/api/v1/health`` and stops it on exit;
``srv.kill()`` sends SIGKILL (no shutdown), ``srv.start()`` brings it back on the same
port.  A thin wrapper over ``trustscout.sim.server.LocalServer`` so tests, the simulator
and the load benchmark start servers the same way.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from trustscout.sim.server import LocalServer


@contextmanager
def serving(database_url: str, log: Path | None = None, env: dict[str, str] | None = None) -> Iterator[LocalServer]:
    srv = LocalServer(database_url, log=log, env=env)
    srv.start()
    try:
        yield srv
    finally:
        srv.stop()
