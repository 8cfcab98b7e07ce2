"""Start a real TrustScout server in a subprocess on a free loopback port.

Used by ``trustscout simulate`` (when no ``--url`` is given), the load benchmark and the
fault tests: the server is ``trustscout serve`` itself, so what is measured or killed is what
researchers run.  The process stops when the context exits; ``kill()`` sends SIGKILL to test
recovery, and ``start()`` brings it back on the same port.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from types import TracebackType

import httpx


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class ServerError(RuntimeError):
    pass


def local_preview(study: str, kind: str = "simulated", hours: float = 24.0) -> str:
    """A preview token for a server started with this process's settings (same secret)."""
    from trustscout.settings import Settings
    from trustscout.signing import mint_preview, server_key

    return mint_preview(server_key(Settings()), study, kind, hours=hours)


class LocalServer:
    """``with LocalServer(database_url) as srv: srv.url``."""

    def __init__(
        self,
        database_url: str,
        port: int | None = None,
        workers: int = 1,
        env: dict[str, str] | None = None,
        log: Path | None = None,
        startup_timeout: float = 30.0,
    ) -> None:
        self.database_url = database_url
        self.port = port or free_port()
        self.workers = workers
        self.extra_env = env or {}
        self.log = log
        self.startup_timeout = startup_timeout
        self.proc: subprocess.Popen[bytes] | None = None

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def command(self) -> list[str]:
        cmd = [sys.executable, "-m", "trustscout.cli", "serve", "--host", "127.0.0.1", "--port", str(self.port)]
        if self.workers != 1:
            cmd += ["--workers", str(self.workers)]
        return cmd

    def start(self) -> LocalServer:
        env = {**os.environ, "DATABASE_URL": self.database_url, **self.extra_env}
        env.setdefault("TRUSTSCOUT_ENV", "development")
        out = open(self.log, "ab") if self.log else subprocess.DEVNULL  # noqa: SIM115
        self.proc = subprocess.Popen(
            self.command(), env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True
        )
        try:
            self.wait_healthy()
        except BaseException:  # not answering in time: stop it, or it outlives the caller
            self.stop()
            raise
        return self

    def wait_healthy(self) -> None:
        deadline = time.monotonic() + self.startup_timeout
        while time.monotonic() < deadline:
            if self.proc is not None and self.proc.poll() is not None:
                raise ServerError(f"the server exited with status {self.proc.returncode} while starting")
            try:
                if httpx.get(f"{self.url}/api/v1/health", timeout=1.0).status_code == 200:
                    return
            except httpx.TransportError:
                pass
            time.sleep(0.1)
        raise ServerError(f"the server did not answer on {self.url} within {self.startup_timeout:g} s")

    def kill(self) -> None:
        """SIGKILL the whole process group (uvicorn and any workers): no shutdown, no flush."""
        if self.proc is not None and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(10)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.kill()
        self.proc = None

    def __enter__(self) -> LocalServer:
        return self.start()

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.stop()
