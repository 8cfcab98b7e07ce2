"""Screenshots of the console summary's views at 1440 px wide, for the README.

Starts the real server on a temporary SQLite database with wang2016 (120 simulated
participants, bulk-seeded: 60 conditions of 4 factors) and demo (12 bots playing it through
the participant API, with the weak sensors of the summary tests so the robot errs; it has
trust and workload scales and in-mission probes), logs a
researcher in in Debian's Chromium and saves, next to this file, the grouped table and
each plot as it appears on the page:

    .venv/bin/python docs/screenshots/make_summary.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT))

from playwright.sync_api import sync_playwright  # noqa: E402
from tests.e2e.server import CHROMIUM, CHROMIUM_ARGS  # noqa: E402
from tests.export.seeding import seed_study  # noqa: E402
from tests.support.databases import fresh_database, load_config  # noqa: E402
from tests.support.server import serving  # noqa: E402
from tests.web.test_console_summary import demo_erring  # noqa: E402

from trustscout.services import researchers  # noqa: E402
from trustscout.sim.answers import AnswerKey  # noqa: E402
from trustscout.sim.driver import RunSpec, run  # noqa: E402
from trustscout.sim.server import local_preview  # noqa: E402
from trustscout.store.database import Database  # noqa: E402
from trustscout.study.config.loader import parse_text  # noqa: E402

EMAIL, PASSWORD = "screenshots@example.org", "a long enough password"
WANG = ROOT / "experiment_configs" / "wang2016.yaml"
VIEWS = {  # file name → (study, element on the summary page)
    "summary-table": ("wang2016", "[data-testid=summary-by-factor]"),
    "summary-marginals": ("wang2016", "#plot-marginals"),
    "summary-interaction": ("wang2016", "#plot-interaction"),
    "summary-missions": ("wang2016", "#plot-missions"),
    "summary-agreement": ("wang2016", "#plot-agreement"),
    "summary-flow": ("wang2016", "#plot-flow"),
    "summary-trust": ("demo", "#plot-trust"),
    "summary-probes": ("demo", "#plot-probes"),
    "summary-demo-missions": ("demo", "#plot-missions"),
    "summary-no-surveys": ("wang2016", "#plot-trust"),
}


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp, fresh_database("sqlite", Path(tmp)) as url:
        load_config(url, demo_erring())
        db = Database(url)
        seed_study(db, WANG, 0, simulated=120, seed=3)
        researchers.create(db, EMAIL, PASSWORD)
        db.dispose()
        with serving(url, log=Path(tmp) / "server.log") as srv:
            run(RunSpec(url=srv.url, study="demo", participants=12, concurrency=4, human_model="trust", seed=5,
                        preview=local_preview("demo")), key=AnswerKey.from_config(parse_text(demo_erring())))
            shoot(srv.url)


def shoot(base: str) -> None:
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1440, "height": 900})
        page.set_default_timeout(300_000)  # plots are drawn on request; a busy machine is slow
        page.goto(f"{base}/console/login")
        page.fill("input[name=email]", EMAIL)
        page.fill("input[name=password]", PASSWORD)
        page.click("button[type=submit]")
        for slug in ("wang2016", "demo"):
            page.goto(f"{base}/console/studies/{slug}/summary?include_simulated=true", wait_until="networkidle")
            for name, (study, selector) in VIEWS.items():
                if study == slug:
                    page.locator(selector).screenshot(path=str(HERE / f"{name}.png"))
                    print("wrote", name)
        browser.close()


if __name__ == "__main__":
    main()
