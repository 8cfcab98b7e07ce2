"""The lean oTree bot (``bench/otree_driver.py``) on recorded oTree 6.0.15 pages, no network.

``fixtures/otree_choice.html`` and ``otree_results.html`` were saved from ``otree
prodserver`` serving the app of ``bench/otree_app.py``.  A stub server on 127.0.0.1 plays
oTree's part of one participant's visit as oTree answers it: empty redirects framed as
chunked bodies, the session cookie, then those recorded pages.
"""

from __future__ import annotations

import asyncio
import random
from pathlib import Path
from urllib.parse import parse_qs

import pytest
from bench.otree_driver import CHOICE_LABEL, OTreeBot, page_name, parse_form
from bench.versus_otree import _decisions_ms

FIXTURES = Path(__file__).parent / "fixtures"
CHOICE = (FIXTURES / "otree_choice.html").read_text()
RESULTS = (FIXTURES / "otree_results.html").read_text()
DONE = "<!DOCTYPE html><html><body><p>No more pages left.</p></body></html>"


def test_the_recorded_choice_page_offers_both_choices_and_posts_to_itself() -> None:
    form = parse_form(CHOICE)
    assert form is not None
    assert form.radios == {"choice": ["gear", "no_gear"]}
    assert form.action is None
    assert form.hidden == {}


def test_the_recorded_results_page_is_a_form_with_nothing_to_choose() -> None:
    form = parse_form(RESULTS)
    assert form is not None and form.radios == {} and form.hidden == {}


def test_hidden_fields_are_read_in_every_quoting_and_get_forms_are_passed_over() -> None:
    html = ("<form method='get' action='/search'><input type=hidden name=q value=x></form>"
            "<FORM method=\"POST\" action=\"/p/abc/app/Page/3\">"
            "<input type=\"hidden\" name=\"csrftoken\" value=\"12345\">"
            "<input type='hidden' name='_timeout' value=''><input type=hidden name=n value=7>"
            "<input type=\"radio\" name=\"pick\" value=\"a\"><input type=\"radio\" name=\"pick\" value=\"b\">"
            "<input type=\"text\" name=\"free\"></FORM>")
    form = parse_form(html)
    assert form is not None
    assert form.action == "/p/abc/app/Page/3"
    assert form.hidden == {"csrftoken": "12345", "_timeout": "", "n": "7"}
    assert form.radios == {"pick": ["a", "b"]}
    assert parse_form(DONE) is None


def test_page_names_label_requests_as_the_benchmark_counts_them() -> None:
    assert page_name("/p/uf7l4z10/scout/Choice/1") == "Choice"
    assert page_name("/p/uf7l4z10/scout/Results/20") == "Results"
    assert page_name("/join/munodike?participant_label=a") == "/join"
    assert page_name("/InitializeParticipant/uf7l4z10") == "/InitializeParticipant"


def _redirect(status: int, to: str, cookie: str = "") -> bytes:
    head = f"HTTP/1.1 {status} Redirect\r\nlocation: {to}\r\nTransfer-Encoding: chunked\r\n"
    if cookie:
        head += f"set-cookie: {cookie}\r\n"
    return (head + "\r\n").encode() + b"0\r\n\r\n"


def _page(html: str) -> bytes:
    body = html.encode()
    return f"HTTP/1.1 200 OK\r\ncontent-length: {len(body)}\r\ncontent-type: text/html\r\n\r\n".encode() + body


def _otree(method: str, path: str, body: str) -> bytes:
    """What oTree answers to one participant's visit of one round."""
    if path.startswith("/join/"):
        return _redirect(302, "/InitializeParticipant/p1", "session=s1; path=/; HttpOnly; SameSite=lax")
    if path == "/InitializeParticipant/p1":
        return _redirect(307, "/p/p1/scout/Choice/1")
    if (method, path) == ("GET", "/p/p1/scout/Choice/1"):
        return _page(CHOICE)
    if (method, path) == ("POST", "/p/p1/scout/Choice/1") and parse_qs(body).get("choice") in (["gear"], ["no_gear"]):
        return _redirect(302, "/p/p1/scout/Results/2")
    if method == "GET" and path == "/p/p1/scout/Results/2":
        return _page(RESULTS)
    if (method, path) == ("POST", "/p/p1/scout/Results/2") and body == "":
        return _redirect(302, "/OutOfRangeNotification/p1")
    if path == "/OutOfRangeNotification/p1":
        return _page(DONE)
    return b"HTTP/1.1 500 Unexpected\r\ncontent-length: 0\r\n\r\n"


def test_a_participant_is_played_to_the_end_with_its_redirects_cookie_and_choice() -> None:
    seen: list[tuple[str, str, str, str]] = []
    connections = []

    async def serve(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        connections.append(1)
        while True:
            try:
                head = (await reader.readuntil(b"\r\n\r\n")).decode()
            except asyncio.IncompleteReadError:
                break
            method, path, _ = head.split("\r\n", 1)[0].split(" ")
            headers = dict(line.lower().split(": ", 1) for line in head.strip().split("\r\n")[1:])
            body = (await reader.readexactly(int(headers.get("content-length", "0")))).decode()
            seen.append((method, path, headers.get("cookie", ""), body))
            writer.write(_otree(method, path, body))
            await writer.drain()
        writer.close()

    async def go() -> OTreeBot:
        server = await asyncio.start_server(serve, "127.0.0.1", 0)
        port = server.sockets[0].getsockname()[1]
        bot = OTreeBot("127.0.0.1", port, "/join/munodike", "sim-1", random.Random(1))
        await bot.run()
        server.close()
        return bot

    bot = asyncio.run(go())
    record = bot.record
    assert record.error is None and record.completed
    assert [(m, p) for m, p, _, _ in seen] == [
        ("GET", "/join/munodike?participant_label=sim-1"), ("GET", "/InitializeParticipant/p1"),
        ("GET", "/p/p1/scout/Choice/1"), ("POST", "/p/p1/scout/Choice/1"), ("GET", "/p/p1/scout/Results/2"),
        ("POST", "/p/p1/scout/Results/2"), ("GET", "/OutOfRangeNotification/p1")]
    assert [cookie for _, _, cookie, _ in seen[1:]] == ["session=s1"] * 6  # the cookie goes back every time
    assert len(connections) == 1  # one kept-alive connection for the whole visit
    # every request is counted, redirects too, and exactly one of them is a choice
    assert [(q.endpoint, q.status) for q in record.requests] == [
        ("GET /join", 302), ("GET /InitializeParticipant", 307), ("GET Choice", 200), (CHOICE_LABEL, 302),
        ("GET Results", 200), ("POST Results", 302), ("GET /OutOfRangeNotification", 200)]
    assert record.steps == 2
    (decision,) = _decisions_ms([record], CHOICE_LABEL)  # the POST and the redirected GET of the result
    assert decision == pytest.approx((record.requests[3].seconds + record.requests[4].seconds) * 1000)
