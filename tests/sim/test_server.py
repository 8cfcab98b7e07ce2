"""``LocalServer``: a server that does not answer in time is stopped, not left running."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from trustscout.sim import server as server_module
from trustscout.sim.server import LocalServer, ServerError


def test_a_server_that_does_not_answer_in_time_is_stopped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    started: list[subprocess.Popen[bytes]] = []
    real = subprocess.Popen

    def popen(*args: object, **kwargs: object) -> subprocess.Popen[bytes]:
        started.append(real(*args, **kwargs))  # type: ignore[call-overload]
        return started[-1]

    monkeypatch.setattr(server_module.subprocess, "Popen", popen)
    srv = LocalServer(f"sqlite:///{tmp_path / 'never.db'}", startup_timeout=0.05)
    try:
        with pytest.raises(ServerError, match="did not answer"):
            srv.start()
        assert len(started) == 1
        assert started[0].poll() is not None, "the server process outlived the failed start"
    finally:
        for proc in started:
            if proc.poll() is None:
                proc.kill()
                proc.wait(10)
