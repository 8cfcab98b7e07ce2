"""Settings from the environment: a bad value is named at start-up, as one line."""

from __future__ import annotations

import pytest

from trustscout.cli import main


@pytest.mark.parametrize("url", ["", "trustscout.db", "mysql://root@localhost/x", "sqlite:/x.db"])
def test_a_database_url_the_app_cannot_use_is_one_clear_error(url, monkeypatch, capsys) -> None:
    monkeypatch.setenv("DATABASE_URL", url)
    assert main(["db", "upgrade"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: Settings: DATABASE_URL must start with sqlite:/// or postgresql+psycopg://")
    assert "Traceback" not in err and err.count("\n") == 1


def test_the_usual_urls_are_accepted(monkeypatch, tmp_path) -> None:
    from trustscout.settings import Settings

    for url in (f"sqlite:///{tmp_path / 'x.db'}", "postgresql+psycopg://postgres@127.0.0.1:5432/test",
                "postgresql://postgres@127.0.0.1/test"):
        monkeypatch.setenv("DATABASE_URL", url)
        assert Settings().database_url == url
