"""Loading a config in the console reports what ``trustscout study validate`` reports."""

from __future__ import annotations

import html
from pathlib import Path

from tests.web.console_support import console_app, login

BASE = (Path(__file__).resolve().parents[2] / "experiment_configs" / "wang2016.yaml").read_text(encoding="utf-8")


def _upload(client, csrf: str, name: str, body: bytes):  # type: ignore[no-untyped-def]
    return client.post("/console/studies/load", data={"csrf": csrf},
                       files={"config_file": (name, body, "application/x-yaml")}, follow_redirects=False)


def test_an_upload_shows_every_problem_and_refuses_bad_text_with_its_line(tmp_path) -> None:
    bad = BASE.replace("gear_minutes: 3", "gear_minuets: 3")
    bad = bad.replace('{name: "City Office", threat: armed', '{name: "City Office", threat: gunmen', 1)
    bad = bad.replace("world_seed: 2016", "world_seed: 2016\nlanguage: ../../../etc/x", 1)
    with console_app(tmp_path) as (client, _url):
        csrf = login(client)
        page = _upload(client, csrf, "bad.yaml", bad.encode("utf-8"))
        assert page.status_code == 422
        text = html.unescape(page.text)
        assert "The config has 4 problems; nothing was stored." in text
        assert "unknown field (check its spelling); did you mean 'gear_minutes'?" in text
        assert "unknown threat 'gunmen'" in text
        assert "unknown language '../../../etc/x'; allowed: en" in text

        latin = _upload(client, csrf, "latin.yaml", BASE.replace("City Office", "Caf\u00e9", 1).encode("latin-1"))
        assert latin.status_code == 422
        assert "not UTF-8 text (byte 0xe9 on line" in html.unescape(latin.text)

        # 10**5 repeated values: refused, and bounded even where it is not (no billion here).
        bomb = "a0: &a0 lol\n" + "".join(
            f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]\n" for i in range(1, 6)) + "title: *a5\n"
        refused = _upload(client, csrf, "bomb.yaml", bomb.encode())
        assert refused.status_code == 422
        assert "repeat more than 10,000 values" in html.unescape(refused.text)

