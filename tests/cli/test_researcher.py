"""``trustscout researcher create|grant|revoke|roles`` and ``study load --owner``, as a
researcher types them: what they print, the errors for a mistyped email, study or role,
and the README's first run (create an account, log in, see the demo)."""

from __future__ import annotations

import io
import re
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from tests.support.databases import DEMO, fresh_database

from trustscout.app import create_app
from trustscout.cli import main
from trustscout.settings import Settings

PASSWORD = "a long enough password"
CSRF = re.compile(r'name="csrf" value="([^"]+)"')


@pytest.fixture()
def url(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    with fresh_database("sqlite", tmp_path) as u:
        monkeypatch.setenv("DATABASE_URL", u)
        yield u


def run(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, *argv: str,
        stdin: str = "") -> tuple[int, str, str]:
    monkeypatch.setattr("sys.stdin", io.StringIO(stdin))
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def create(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, email: str,
           *extra: str) -> str:
    code, out, err = run(capsys, monkeypatch, "researcher", "create", email, *extra, stdin=PASSWORD + "\n")
    assert code == 0, err
    return out


def test_the_readme_first_run_shows_the_demo_to_the_first_account(
        url: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    # `make run` loads the demo from the command line, without an owner.
    assert run(capsys, monkeypatch, "study", "load", str(DEMO), "--activate")[0] == 0
    assert "site admin" in create(capsys, monkeypatch, "me@uni.example")
    assert "site admin" not in create(capsys, monkeypatch, "colleague@uni.example")
    with TestClient(create_app(Settings(database_url=url, env="test"))) as client:
        for email, sees in (("me@uni.example", True), ("colleague@uni.example", False)):
            client.cookies.clear()
            token = CSRF.search(client.get("/console/login").text).group(1)  # type: ignore[union-attr]
            r = client.post("/console/login", data={"email": email, "password": PASSWORD, "csrf": token})
            assert r.status_code == 200
            assert ('href="/console/studies/demo"' in r.text) == sees
            assert (client.get("/console/studies/demo").status_code == 200) == sees


def test_grant_revoke_and_roles_say_what_changed(
        url: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    run(capsys, monkeypatch, "study", "load", str(DEMO))
    create(capsys, monkeypatch, "admin@uni.example")
    create(capsys, monkeypatch, "ana@uni.example")
    code, out, _ = run(capsys, monkeypatch, "researcher", "grant", "ana@uni.example", "demo", "viewer")
    assert (code, out) == (0, "ana@uni.example is now viewer of study 'demo'\n")
    code, out, _ = run(capsys, monkeypatch, "researcher", "grant", "ana@uni.example", "demo", "analyst")
    assert out == "ana@uni.example is now (was viewer) analyst of study 'demo'\n"
    code, out, _ = run(capsys, monkeypatch, "researcher", "roles", "demo")
    assert out.splitlines() == ["demo\tanalyst\tana@uni.example", "site admins (every study): admin@uni.example"]
    code, out, _ = run(capsys, monkeypatch, "researcher", "revoke", "ana@uni.example", "demo")
    assert (code, out) == (0, "ana@uni.example is no longer analyst of study 'demo'\n")


@pytest.mark.parametrize(("argv", "message"), [
    (("grant", "nobody@uni.example", "demo", "viewer"), "error: no researcher account 'nobody@uni.example'"),
    (("grant", "ana@uni.example", "nosuch", "viewer"), "error: no study 'nosuch'"),
    (("grant", "ana@uni.example", "demo", "boss"), "error: unknown role 'boss'; roles: owner, analyst, viewer"),
    (("revoke", "ana@uni.example", "demo"), "error: ana@uni.example has no role in 'demo'"),
    (("roles", "nosuch"), "error: no study 'nosuch'"),
])
def test_a_mistyped_command_exits_2_with_one_clear_line(
        url: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
        argv: tuple[str, ...], message: str) -> None:
    run(capsys, monkeypatch, "study", "load", str(DEMO))
    create(capsys, monkeypatch, "ana@uni.example")
    code, out, err = run(capsys, monkeypatch, "researcher", *argv)
    assert code == 2 and out == ""
    assert err.startswith(message) and err.count("\n") == 1


def test_study_load_owner_gives_the_study_an_owner_and_refuses_an_unknown_one(
        url: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    create(capsys, monkeypatch, "admin@uni.example")
    create(capsys, monkeypatch, "pi@uni.example")
    code, _, err = run(capsys, monkeypatch, "study", "load", str(DEMO), "--owner", "pj@uni.example")
    assert code == 2 and "no researcher account 'pj@uni.example'" in err and "nothing was stored" in err
    assert run(capsys, monkeypatch, "study", "versions", "demo")[0] == 2
    code, out, _ = run(capsys, monkeypatch, "study", "load", str(DEMO), "--owner", "pi@uni.example")
    assert code == 0 and out.endswith("; owner pi@uni.example\n")
    assert run(capsys, monkeypatch, "researcher", "roles")[1].splitlines()[0] == "demo\towner\tpi@uni.example"
