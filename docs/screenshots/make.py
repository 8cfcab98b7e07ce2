"""Screenshots of each participant screen at 1280 × 720, for the README.

Starts the real server on a temporary SQLite database (the same way the browser tests do),
plays the demo study's transparent condition in Debian's Chromium and saves one PNG per
screen next to this file:

    .venv/bin/python docs/screenshots/make.py
"""

from __future__ import annotations

import sys
import tempfile
import uuid
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from playwright.sync_api import sync_playwright  # noqa: E402
from tests.e2e.player import Player  # noqa: E402
from tests.e2e.server import ASK_SLUG, CHROMIUM, CHROMIUM_ARGS, running_server  # noqa: E402


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp, running_server(Path(tmp)) as server, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 720})
        page.route("https://app.prolific.com/**", lambda route: route.abort())
        player = Player(page)

        def shot(name: str) -> None:
            page.mouse.move(0, 0)
            page.wait_for_timeout(1100)  # the marker's walk and the report hold are over
            page.screenshot(path=str(HERE / f"{name}.png"))
            print("wrote", name)

        player.arrive(server.url, ASK_SLUG, PROLIFIC_PID="screenshot" + uuid.uuid4().hex[:8])
        step = player.play_until("consent")
        shot("01-consent")
        step = player.play_until("survey")
        shot("02-survey")
        step = player.play_until("instructions")
        shot("03-instructions")
        step = player.play_until("encounter", when=lambda s: s["on_demand"] and s["building"]["index"] > 1)
        shot("04-mission")
        first = step["on_demand"][0]["id"]
        page.locator(f"[data-testid=ask-robot][data-question={first}]").click()
        page.locator(f"[data-answer={first}]").wait_for()
        shot("05-ask-robot")
        player.answer()
        shot("06-outcome")
        player.play_until("completion")
        shot("07-completion")
        browser.close()


if __name__ == "__main__":
    main()
