"""Login throttling does what the README's console section promises, for an email with an
account and for one without (on SQLite and PostgreSQL)."""

from __future__ import annotations

import re
from collections.abc import Iterator
from datetime import datetime, timedelta
from pathlib import Path

import pytest
from tests.support.databases import ROOT, fresh_database

from trustscout.services import researchers
from trustscout.services.researchers import Login
from trustscout.store.base import utcnow
from trustscout.store.database import Database

KINDS = [pytest.param("sqlite", id="sqlite"), pytest.param("postgres", id="postgres", marks=pytest.mark.postgres)]
KNOWN, PASSWORD = "known@example.org", "the right password"
UNKNOWN = "nobody-here@example.org"
WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9, "ten": 10}


def readme_promise() -> dict[str, object]:
    """The numbers of the README's login sentence, read from the README itself."""
    text = " ".join((ROOT / "README.md").read_text("utf-8").split())
    m = re.search(r"After (\w+) wrong passwords the login slows down \(([\d\s,s…]+?) between tries\); "
                  r"after (\w+) the account locks for (\d+) minutes", text)
    assert m, "the README no longer states the login throttle"
    delays = [int(d) for d in re.findall(r"(\d+) s", m.group(2))]
    return {"slow_after": WORDS[m.group(1)], "delays": delays, "lock_after": WORDS[m.group(3)],
            "lock_minutes": int(m.group(4))}


@pytest.fixture(params=KINDS)
def db(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Database]:
    with fresh_database(request.param, tmp_path) as url:
        database = Database(url)
        researchers.create(database, KNOWN, PASSWORD)
        yield database
        database.dispose()


def _fail(db: Database, email: str, at: datetime) -> Login:
    return researchers.authenticate(db, email, "a wrong password", now=at)


@pytest.mark.parametrize("email", [KNOWN, UNKNOWN, UNKNOWN.upper()], ids=["known", "unknown", "unknown-upper-case"])
def test_the_slowdown_starts_where_the_readme_says_for_known_and_unknown_emails(db: Database, email: str) -> None:
    promise = readme_promise()
    slow_after, delays = int(promise["slow_after"]), list(promise["delays"])  # type: ignore[call-overload]
    t = utcnow()
    # The tries before the slowdown are answered at once, each one checked.
    for _ in range(slow_after):
        assert _fail(db, email, t).reason == "bad_credentials"
    # From then on each wrong password makes the next try wait 2 s, 4 s, 8 s …
    for delay in delays:
        early = _fail(db, email, t)
        assert (early.reason, early.retry_after_s) == ("wait", delay)
        t += timedelta(seconds=delay)
        assert _fail(db, email, t).reason == "bad_credentials"


@pytest.mark.parametrize("email", [KNOWN, UNKNOWN], ids=["known", "unknown"])
def test_after_the_readmes_number_of_failures_the_email_locks_for_its_minutes(db: Database, email: str) -> None:
    promise = readme_promise()
    lock_after, minutes = int(promise["lock_after"]), int(promise["lock_minutes"])  # type: ignore[call-overload]
    t = utcnow()
    failures = 0
    while failures < lock_after:
        r = _fail(db, email, t)
        if r.reason == "bad_credentials":
            failures += 1
        t += timedelta(seconds=max(r.retry_after_s, 0) + 0.001)  # wait as told, then try again
    locked = researchers.authenticate(db, email, PASSWORD, now=t)
    assert locked.reason == "locked"
    assert locked.retry_after_s == minutes * 60
    # Even the right password is refused until the lock ends, then a known account gets in.
    later = t + timedelta(minutes=minutes, seconds=1)
    after = researchers.authenticate(db, email, PASSWORD, now=later)
    assert after.ok is (email == KNOWN)
