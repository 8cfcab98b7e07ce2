"""``trustscout token`` mints what the server accepts; ``simulate --url`` insists on one."""

from __future__ import annotations

import pytest
from tests.conftest import TEST_SECRET

from trustscout.cli import main
from trustscout.signing import BadToken, verify_preview


def test_a_minted_token_verifies_with_the_servers_secret_only(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["token", "demo", "--kind", "test", "--condition", "transparent", "--hours", "2"]) == 0
    token = capsys.readouterr().out.strip()
    claims = verify_preview(TEST_SECRET.encode(), token, "demo")
    assert claims["kind"] == "test" and claims["condition"] == "transparent"
    with pytest.raises(BadToken):
        verify_preview(b"another-secret-entirely", token, "demo")


def test_simulate_against_a_url_without_a_token_says_how_to_get_one(capsys: pytest.CaptureFixture[str],
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("TRUSTSCOUT_SIMULATE_TOKEN", raising=False)
    code = main(["simulate", "--study", "demo", "--participants", "1", "--url", "http://127.0.0.1:9"])
    assert code == 2
    assert "trustscout token demo --kind simulated" in capsys.readouterr().err
