"""The app's error handling seen through HTTP."""

from __future__ import annotations


def test_a_text_that_exceeds_its_bounds_only_at_run_time_is_a_prompt_clean_error(tmp_path) -> None:
    """The override renders for the sample building at load, but builds 20,000 characters
    for real buildings: the participant's request fails at once with the template named."""
    from fastapi.testclient import TestClient

    from tests.support.databases import DEMO, fresh_database, load_config
    from tests.support.driver import Player
    from trustscout.app import create_app
    from trustscout.settings import Settings

    text = DEMO.read_text(encoding="utf-8").replace("explanation_sets:\n", (
        "templates:\n  decision: \"{% if building == 'sample building' %}Done.{% else %}"
        "{{ 'x' * 20000 }}{% endif %}\"\nexplanation_sets:\n"), 1)
    with fresh_database("sqlite", tmp_path) as url:
        load_config(url, text)
        with TestClient(create_app(Settings(database_url=url, env="test"))) as client:
            p = Player(client, params={"label": "bounded"}, quiz_answers={"gear_cost": "Three minutes",
                                                                          "who_decides": "You"})
            p.arrive()
            for _ in range(60):  # consent, surveys, instructions … up to the first building
                r = p.submit(p.payload(p.step, lambda s: "gear"))
                if r.status_code != 200:
                    break
                p.step = r.json()["step"]
            assert r.status_code == 500
            assert "template 'decision'" in r.json()["detail"]
            assert "20,000 characters or items; at most 10,000" in r.json()["detail"]
