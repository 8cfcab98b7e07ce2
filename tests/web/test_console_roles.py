"""An owner shares a study from its console page; the collaborator sees what the role allows."""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import select

from tests.web.console_support import console_app, login
from trustscout.services import access, researchers
from trustscout.store.database import Database
from trustscout.store.models import AuditLog

PASSWORD = "another long password"


def test_an_owner_shares_the_study_and_cannot_leave_it_without_an_owner(tmp_path: Path) -> None:
    with console_app(tmp_path) as (client, url):  # its researcher is the first: site admin
        db = Database(url)
        researchers.create(db, "olga@lab.example", PASSWORD)
        researchers.create(db, "ana@lab.example", PASSWORD)
        access.grant(db, "olga@lab.example", "demo", "owner")

        csrf = login(client, "olga@lab.example", PASSWORD)
        page = client.get("/console/studies/demo")
        assert 'data-testid="grant-form"' in page.text and "olga@lab.example" in page.text
        r = client.post("/console/studies/demo/roles", follow_redirects=False,
                        data={"csrf": csrf, "email": "ana@lab.example", "role": "analyst"})
        assert r.status_code == 303 and r.headers["location"] == "/console/studies/demo#roles"
        members = client.get("/console/studies/demo").text
        assert "ana@lab.example</td><td>analyst</td><td>olga@lab.example" in members
        for data, message in (({"email": "olga@lab.example", "role": "viewer"}, "only owner of &#39;demo&#39;"),
                              ({"email": "olga@lab.example", "role": "remove"}, "only owner of &#39;demo&#39;"),
                              ({"email": "ghost@lab.example", "role": "viewer"}, "no researcher account"),
                              ({"email": "ana@lab.example", "role": "root"}, "unknown role &#39;root&#39;")):
            r = client.post("/console/studies/demo/roles", data={"csrf": csrf, **data})
            assert r.status_code == 422 and message in r.text, data
        forged = client.post("/console/studies/demo/roles", data={"email": "ana@lab.example", "role": "owner"})
        assert forged.status_code == 403

        client.cookies.clear()
        login(client, "ana@lab.example", PASSWORD)
        page = client.get("/console/studies/demo")
        assert page.status_code == 200
        # An analyst's page offers no control the server would refuse.
        for owner_only in ('grant-form', 'payments.csv', '/erase"', 'data-testid="pause"', '/preview"'):
            assert owner_only not in page.text, owner_only
        assert client.get("/console/studies/demo/export.zip").status_code == 200
        assert client.get("/console/studies/demo/payments.csv").status_code == 403
        with db.read() as s:
            grants = s.scalars(select(AuditLog).where(AuditLog.action == "role.grant")).all()
        assert [(g.actor, g.details["researcher"], g.details["role"]) for g in grants] == [
            ("cli", "olga@lab.example", "owner"), ("olga@lab.example", "ana@lab.example", "analyst")]
        db.dispose()
