"""``trustscout serve``: a participant's connection outlives a think pause, and requests are
not logged unless asked for."""

from __future__ import annotations

import socket
import time
from pathlib import Path

from tests.support.databases import fresh_database
from tests.support.server import serving

REQUEST = b"GET /api/v1/health HTTP/1.1\r\nHost: t\r\n\r\n"


def _answer(sock: socket.socket) -> bytes:
    data = b""
    while b"\r\n\r\n" not in data or not data.rstrip().endswith(b"}"):
        chunk = sock.recv(4096)
        if not chunk:
            break
        data += chunk
    return data


def test_a_connection_stays_open_through_a_participants_pause(tmp_path: Path) -> None:
    log = tmp_path / "server.log"
    with fresh_database("sqlite", tmp_path) as url, serving(url, log=log) as srv:
        host, port = srv.url.removeprefix("http://").split(":")
        with socket.create_connection((host, int(port)), timeout=10) as sock:
            sock.sendall(REQUEST)
            assert _answer(sock).startswith(b"HTTP/1.1 200")
            time.sleep(6.5)  # longer than uvicorn's 5 s default, shorter than a long think
            sock.sendall(REQUEST)
            again = _answer(sock)
    assert again.startswith(b"HTTP/1.1 200"), again
    assert "GET /api/v1/health" not in log.read_text()  # no access log by default
