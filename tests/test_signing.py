"""Preview tokens: only the holder of the server secret can mint one, for one study, for a while."""

from __future__ import annotations

import pytest

from trustscout.signing import BadToken, keyed_hash, mint_preview, verify_preview

KEY = b"k" * 32


def test_a_token_round_trips_with_its_kind_and_condition() -> None:
    token = mint_preview(KEY, "demo", "test", hours=2, condition="transparent", now=1000)
    claims = verify_preview(KEY, token, "demo", now=1000 + 3600)
    assert claims["kind"] == "test" and claims["condition"] == "transparent"


@pytest.mark.parametrize("mutate", [
    lambda t: t[:-2] + ("AA" if t[-2:] != "AA" else "BB"),       # signature changed
    lambda t: t.replace(t.split(".")[1], t.split(".")[1][::-1]),  # claims changed
    lambda t: "v2" + t[2:], lambda t: "", lambda t: "v1..", lambda t: "v1.é.x",
])
def test_a_tampered_token_is_refused(mutate) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(BadToken):
        verify_preview(KEY, mutate(mint_preview(KEY, "demo", "simulated")), "demo")


def test_another_secret_another_study_or_an_expired_token_is_refused() -> None:
    with pytest.raises(BadToken, match="signature"):
        verify_preview(KEY, mint_preview(b"other" * 8, "demo", "simulated"), "demo")
    with pytest.raises(BadToken, match="for study"):
        verify_preview(KEY, mint_preview(KEY, "other", "simulated"), "demo")
    with pytest.raises(BadToken, match="expired"):
        verify_preview(KEY, mint_preview(KEY, "demo", "simulated", hours=1, now=0), "demo", now=3601)


def test_keyed_hashes_depend_on_the_secret() -> None:
    assert keyed_hash(KEY, "identity", 1, "prolific", "x") != keyed_hash(b"j" * 32, "identity", 1, "prolific", "x")
    assert keyed_hash(KEY, "identity", 1, "prolific", "x") == keyed_hash(KEY, "identity", 1, "prolific", "x")
