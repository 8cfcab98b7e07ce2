"""Start the real server for browser runs: migrate a fresh SQLite file, load the demo study
and its variant, serve with uvicorn on a free 127.0.0.1 port, stop on exit."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx
import yaml

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]
#: The demo with the transparent condition for everyone (questions on demand), a
#: prediction before every other building and a shorter report hold.
ASK_SLUG = "demo_ask"


@dataclass(frozen=True)
class Server:
    url: str
    database_url: str


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def ask_variant(path: Path) -> Path:
    cfg = yaml.safe_load((ROOT / "experiment_configs" / "demo.yaml").read_text("utf-8"))
    cfg["slug"] = ASK_SLUG
    cfg["assignment"] = {"strategy": "fixed", "condition": "transparent"}
    cfg["flow"] = {**cfg["flow"], "min_display_ms": 300, "prediction": {"every": 2, "in_practice": True}}
    path.write_text(yaml.safe_dump(cfg, sort_keys=False, allow_unicode=True), "utf-8")
    return path


@contextmanager
def running_server(tmp: Path) -> Iterator[Server]:
    db = f"sqlite:///{tmp / 'e2e.db'}"
    env = {**os.environ, "DATABASE_URL": db, "TRUSTSCOUT_ENV": "development"}
    cli = [str(BIN / "trustscout")]
    subprocess.run([*cli, "db", "upgrade"], env=env, check=True, cwd=ROOT, capture_output=True)
    for config in (ROOT / "experiment_configs" / "demo.yaml", ask_variant(tmp / "demo_ask.yaml")):
        subprocess.run([*cli, "study", "load", str(config), "--activate"], env=env, check=True,
                       cwd=ROOT, capture_output=True)
    port = free_port()
    log_path = tmp / "server.log"
    with log_path.open("wb") as log:
        proc = subprocess.Popen([*cli, "serve", "--host", "127.0.0.1", "--port", str(port)],
                                env=env, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
        url = f"http://127.0.0.1:{port}"
        try:
            deadline = time.monotonic() + 30
            while True:
                try:
                    if httpx.get(url + "/api/v1/health", timeout=1).status_code == 200:
                        break
                except httpx.HTTPError:
                    pass
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"server did not start: {log_path.read_text()}")
                time.sleep(0.1)
            yield Server(url, db)
        finally:
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
