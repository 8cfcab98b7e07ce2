"""Idempotent, conflicting, stale and malformed submissions; token isolation."""

from __future__ import annotations

import httpx

from tests.support.driver import Player, follow

DEMO_QUIZ = {"gear_cost": "Three minutes", "who_decides": "You"}


def _at_encounter(client: httpx.Client, label: str) -> Player:
    p = Player(client, params={"label": label}, quiz_answers=DEMO_QUIZ)
    p.arrive()
    p.play(follow, until=lambda s: s["kind"] == "encounter")
    return p


def test_the_same_submission_twice_gets_the_recorded_response(client: httpx.Client) -> None:
    p = _at_encounter(client, "idem")
    payload = p.payload(p.step, follow)
    seq = p.step["seq"]
    first = p.submit(payload)
    second = p.submit(payload)
    assert first.status_code == second.status_code == 200
    assert first.content == second.content
    assert p.refresh()["seq"] == seq + 1  # recorded once: one step further, not two


def test_the_same_seq_with_another_payload_is_a_conflict(client: httpx.Client) -> None:
    p = _at_encounter(client, "conflict")
    choice = follow(p.step)
    other = "no_gear" if choice == "gear" else "gear"
    assert p.submit(p.payload(p.step, follow)).status_code == 200
    r = p.submit({**p.payload(p.step, follow), "choice": other})
    assert r.status_code == 409
    assert r.json()["expected_seq"] == p.step["seq"] + 1
    assert "answered differently" in r.json()["detail"]


def test_stale_and_future_seqs_are_conflicts_naming_the_expected_seq(client: httpx.Client) -> None:
    p = _at_encounter(client, "stale")
    seq = p.step["seq"]
    future = client.post("/api/v1/session/steps", headers=p.headers,
                         json={"seq": seq + 3, "kind": "encounter", "payload": {"choice": "gear"}})
    assert future.status_code == 409 and future.json()["expected_seq"] == seq
    p.advance(follow)
    stale = client.post("/api/v1/session/steps", headers=p.headers,
                        json={"seq": seq - 1, "kind": "debrief", "payload": {}})
    assert stale.status_code == 409 and stale.json()["expected_seq"] == seq + 1


def test_malformed_input_is_422_naming_the_field(client: httpx.Client) -> None:
    p = _at_encounter(client, "malformed")
    bad_choice = p.submit({"choice": "maybe"})
    assert bad_choice.status_code == 422
    assert bad_choice.json()["detail"][0]["loc"] == ["payload", "choice"]
    wrong_kind = client.post("/api/v1/session/steps", headers=p.headers,
                             json={"seq": p.step["seq"], "kind": "survey", "payload": {}})
    assert wrong_kind.status_code == 422 and wrong_kind.json()["detail"][0]["loc"] == ["body", "kind"]
    no_seq = client.post("/api/v1/session/steps", headers=p.headers, json={"kind": "encounter"})
    assert no_seq.status_code == 422 and no_seq.json()["detail"][0]["loc"] == ["body", "seq"]
    not_json = client.post("/api/v1/session/steps", headers=p.headers, content=b"{nope")
    assert not_json.status_code == 422
    # Nothing was recorded: the same step still waits.
    seq = p.step["seq"]
    assert p.refresh()["seq"] == seq


def test_a_survey_missing_a_required_answer_names_the_item(client: httpx.Client) -> None:
    p = Player(client, params={"label": "survey-422"}, quiz_answers=DEMO_QUIZ)
    p.arrive()
    p.play(follow, until=lambda s: s["kind"] == "survey")
    answers = p.payload(p.step, follow)["answers"]
    missing = next(iter(answers))
    del answers[missing]
    r = p.submit({"answers": answers})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["payload", "answers", missing]


def test_a_token_opens_only_its_own_session(client: httpx.Client) -> None:
    a = _at_encounter(client, "owner-a")
    b = Player(client, params={"label": "owner-b"})
    b.arrive()
    assert a.refresh()["kind"] == "encounter" and b.refresh()["kind"] == "eligibility"
    forged = {"Authorization": "Bearer " + a.token[:-2] + ("AA" if a.token[-2:] != "AA" else "BB")}
    assert client.get("/api/v1/session", headers=forged).status_code == 404
    assert client.get("/api/v1/session").status_code == 404
    r = client.post("/api/v1/session/steps", headers=forged,
                    json={"seq": a.step["seq"], "kind": "encounter", "payload": {"choice": "gear"}})
    assert r.status_code == 404 and r.json()["detail"] == "unknown session"


def test_an_unknown_study_is_404_with_a_message(client: httpx.Client) -> None:
    r = client.post("/api/v1/sessions", json={"study": "nosuch", "params": {}})
    assert r.status_code == 404 and "nosuch" in r.json()["detail"]
    assert client.get("/api/v1/studies/demo").json()["min_screen"] == {"width": 1024, "height": 600}
