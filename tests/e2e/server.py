"""The server for browser runs, started with the shared test support (tests/support): a
fresh migrated SQLite file, every shipped study and a variant of the demo loaded, ``trustscout serve``
on a free 127.0.0.1 port, stopped on exit."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import yaml

from tests.support.databases import DEMO, ROOT, fresh_database, load_config
from tests.support.server import serving

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]
#: The demo with the transparent condition for everyone (questions on demand), a
#: prediction before every other building (practice included) and a shorter report hold.
ASK_SLUG = "demo_ask"
#: Every shipped study; the demo is loaded as it is, the others too (map screens are checked
#: for each of them).
SHIPPED = sorted((ROOT / "experiment_configs").glob("*.yaml"))


@dataclass(frozen=True)
class Server:
    url: str
    database_url: str


def ask_variant() -> str:
    cfg = yaml.safe_load(DEMO.read_text("utf-8"))
    cfg["slug"] = ASK_SLUG
    cfg["assignment"] = {"strategy": "fixed", "condition": "transparent"}
    cfg["flow"] = {**cfg["flow"], "min_display_ms": 300, "prediction": {"every": 2, "in_practice": True}}
    return yaml.safe_dump(cfg, sort_keys=False, allow_unicode=True)


@contextmanager
def running_server(tmp: Path) -> Iterator[Server]:
    with fresh_database("sqlite", tmp) as url:
        load_config(url, DEMO)
        load_config(url, ask_variant())
        for path in SHIPPED:
            if path != DEMO:
                load_config(url, path)
        with serving(url, log=tmp / "server.log") as srv:
            yield Server(srv.url, url)
