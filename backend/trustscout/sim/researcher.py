"""Asking a running server, as a researcher, which condition each bot was in.

The participant API rightly never tells a participant their condition, so ``trustscout
simulate --url`` logs in to the console with a researcher account (the login form, its
double-submit CSRF cookie included) and reads ``/api/v1/researcher/studies/{slug}/simulated/
conditions``, which needs the analyst role in the study and answers only for simulated and
test sessions.  The password is never a command-line argument (it would show in ``ps``).
"""

from __future__ import annotations

import httpx

LOGIN_CSRF = "ts_login_csrf"
COOKIE = "ts_console"


class ResearcherError(Exception):
    """A refusal worth telling the user as it is (wrong password, no role, unreachable)."""


def _detail(resp: httpx.Response) -> str:
    try:
        body = resp.json()
    except ValueError:
        return f"HTTP {resp.status_code}"
    detail = body.get("detail") if isinstance(body, dict) else None
    return f"HTTP {resp.status_code}: {detail}" if detail else f"HTTP {resp.status_code}"


def fetch_conditions(url: str, slug: str, email: str, password: str, timeout: float = 30.0) -> dict[str, str]:
    """Bot label → cell id, read from the server at ``url`` as researcher ``email``."""
    base = url.rstrip("/")
    try:
        with httpx.Client(base_url=base, timeout=timeout, follow_redirects=False) as client:
            client.get("/console/login").raise_for_status()
            csrf = client.cookies.get(LOGIN_CSRF)
            if not csrf:
                raise ResearcherError(f"{base}/console/login set no login cookie; is this a TrustScout server?")
            resp = client.post("/console/login", data={"email": email, "password": password, "csrf": csrf})
            if resp.status_code != 303 or not client.cookies.get(COOKIE):
                reason = {401: "wrong email or password", 429: "too many failed logins; wait and retry"}
                raise ResearcherError(f"could not log in as {email}: "
                                      f"{reason.get(resp.status_code, f'HTTP {resp.status_code}')}")
            resp = client.get(f"/api/v1/researcher/studies/{slug}/simulated/conditions")
            if resp.status_code != 200:
                raise ResearcherError(f"{email} may not read the conditions of {slug!r} ({_detail(resp)}); "
                                      "it needs the analyst role (`trustscout researcher grant`)")
            conditions = resp.json().get("conditions", {})
            client.post("/console/logout", headers={"X-CSRF-Token": _csrf(client)})
    except httpx.HTTPError as exc:
        raise ResearcherError(f"cannot reach {base}: {exc}") from None
    return {str(k): str(v) for k, v in conditions.items()}


def _csrf(client: httpx.Client) -> str:
    """The session's CSRF token, read off the console's front page (to log out again)."""
    import re

    found = re.search(r'name="csrf" value="([^"]+)"', client.get("/console").text)
    return found.group(1) if found else ""
