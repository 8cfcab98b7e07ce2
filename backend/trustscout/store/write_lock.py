"""One SQLite writer at a time, queued in the kernel rather than in SQLite's busy handler.

SQLite lets one connection write at a time; a second writer's ``BEGIN IMMEDIATE`` meets the
busy handler, which sleeps in growing steps (up to 100 ms a try) and polls.  Under load that
made the p99 of a server ten times its median, within one process (threads) and more so
across ``--workers`` processes.  Here a writer first takes an in-process lock, then an
exclusive ``flock`` on a file beside the database: waiters block in the kernel and wake the
moment the holder commits, and a process that dies (SIGKILL) releases its lock with its file
descriptors.  Other programs writing the same file still meet the busy timeout as before.
"""

from __future__ import annotations

import fcntl
import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


class WriteLock:
    def __init__(self, database_path: str | None) -> None:
        self._threads = threading.RLock()
        self._path = f"{database_path}.writelock" if database_path and database_path != ":memory:" else None
        self._fd: int | None = None
        self._pid = 0
        self._depth = 0

    def _file(self) -> int | None:
        if self._path is None:
            return None
        if self._fd is None or self._pid != os.getpid():  # a forked child opens its own
            Path(self._path).parent.mkdir(parents=True, exist_ok=True)
            self._fd = os.open(self._path, os.O_RDWR | os.O_CREAT, 0o600)
            self._pid = os.getpid()
        return self._fd

    @contextmanager
    def held(self) -> Iterator[None]:
        with self._threads:
            fd = self._file()
            first = self._depth == 0
            if fd is not None and first:
                fcntl.flock(fd, fcntl.LOCK_EX)
            self._depth += 1
            try:
                yield
            finally:
                self._depth -= 1
                if fd is not None and first:
                    fcntl.flock(fd, fcntl.LOCK_UN)
