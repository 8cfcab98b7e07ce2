"""Granting and revoking study roles: who ends up able to do what, the errors a mistyped
grant gets, the audit trail, and who is site admin."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from sqlalchemy import select
from tests.support.databases import fresh_database, load_config

from trustscout.services import access, researchers, studies
from trustscout.services.errors import Forbidden, Invalid, NotFound
from trustscout.store.database import Database
from trustscout.store.models import AuditLog, Researcher

PASSWORD = "a long enough password"


@pytest.fixture()
def db(tmp_path: Path) -> Iterator[Database]:
    with fresh_database("sqlite", tmp_path) as url:
        load_config(url)
        d = Database(url)
        yield d
        d.dispose()


def ident(db: Database, email: str) -> int:
    with db.read() as s:
        rid = s.scalar(select(Researcher.id).where(Researcher.email == email))
    assert rid is not None
    return rid


def test_only_the_first_account_or_one_created_with_admin_is_site_admin(db: Database) -> None:
    first = researchers.create(db, "first@lab.example", PASSWORD)
    second = researchers.create(db, "second@lab.example", PASSWORD)
    third = researchers.create(db, "third@lab.example", PASSWORD, admin=True)
    assert [access.is_admin(db, r) for r in (first, second, third)] == [True, False, True]
    # The first account sees the study loaded from the command line without an owner.
    assert access.require(db, first, "demo", "owner") == "admin"
    with pytest.raises(NotFound, match="no study 'demo'"):
        access.require(db, second, "demo", "viewer")
    assert access.admins(db) == ["first@lab.example", "third@lab.example"]


def test_a_grant_takes_effect_replaces_the_previous_role_and_is_audited(db: Database) -> None:
    researchers.create(db, "admin@lab.example", PASSWORD)
    rid = researchers.create(db, "ana@lab.example", PASSWORD)
    assert access.grant(db, "ANA@lab.example", "demo", "viewer", actor="admin@lab.example") is None
    assert access.require(db, rid, "demo", "viewer") == "viewer"
    with pytest.raises(Forbidden, match="is viewer; this needs analyst"):
        access.require(db, rid, "demo", "analyst")
    assert access.grant(db, "ana@lab.example", "demo", " Analyst ") == "viewer"
    assert access.require(db, rid, "demo", "analyst") == "analyst"
    assert access.grant(db, "ana@lab.example", "demo", "analyst") == "analyst"  # no change, no entry
    assert access.revoke(db, "ana@lab.example", "demo") == "analyst"
    with pytest.raises(NotFound):
        access.require(db, rid, "demo", "viewer")
    with db.read() as s:
        entries = [(e.actor, e.action, e.target, e.details) for e in
                   s.scalars(select(AuditLog).where(AuditLog.action.like("role.%")).order_by(AuditLog.id))]
    assert entries == [
        ("admin@lab.example", "role.grant", "demo",
         {"researcher": "ana@lab.example", "role": "viewer", "previous": None}),
        ("cli", "role.grant", "demo", {"researcher": "ana@lab.example", "role": "analyst", "previous": "viewer"}),
        ("cli", "role.revoke", "demo", {"researcher": "ana@lab.example", "previous": "analyst"}),
    ]


@pytest.mark.parametrize(("email", "slug", "role", "error", "message"), [
    ("ghost@lab.example", "demo", "viewer", Invalid, "no researcher account 'ghost@lab.example'"),
    ("ana@lab.example", "nosuch", "viewer", NotFound, "no study 'nosuch'"),
    ("ana@lab.example", "demo", "superuser", Invalid, "unknown role 'superuser'; roles: owner, analyst, viewer"),
    ("ana@lab.example", "demo", "admin", Invalid, "unknown role 'admin'"),
    ("ana@lab.example", "demo", "", Invalid, "unknown role ''"),
])
def test_a_mistyped_grant_changes_nothing_and_says_what_is_wrong(
        db: Database, email: str, slug: str, role: str, error: type[Exception], message: str) -> None:
    researchers.create(db, "admin@lab.example", PASSWORD)
    researchers.create(db, "ana@lab.example", PASSWORD)
    with pytest.raises(error, match=message):
        access.grant(db, email, slug, role)
    assert access.all_grants(db) == []


def test_the_console_cannot_remove_a_studys_only_owner_but_the_command_line_can(db: Database) -> None:
    researchers.create(db, "admin@lab.example", PASSWORD)
    researchers.create(db, "olga@lab.example", PASSWORD)
    researchers.create(db, "otto@lab.example", PASSWORD)
    access.grant(db, "olga@lab.example", "demo", "owner")
    with pytest.raises(Invalid, match="only owner"):
        access.grant(db, "olga@lab.example", "demo", "analyst", keep_an_owner=True)
    with pytest.raises(Invalid, match="only owner"):
        access.revoke(db, "olga@lab.example", "demo", keep_an_owner=True)
    access.grant(db, "otto@lab.example", "demo", "owner")
    access.revoke(db, "olga@lab.example", "demo", keep_an_owner=True)  # otto is still owner
    access.revoke(db, "otto@lab.example", "demo")  # the command line may leave it to the admins
    assert access.all_grants(db) == []


def test_loading_with_an_owner_makes_them_owner_and_an_unknown_owner_stores_nothing(tmp_path: Path) -> None:
    with fresh_database("sqlite", tmp_path) as url:
        db = Database(url)
        researchers.create(db, "admin@lab.example", PASSWORD)
        rid = researchers.create(db, "pi@lab.example", PASSWORD)
        text = (Path(__file__).resolve().parents[2] / "experiment_configs" / "demo.yaml").read_text("utf-8")
        with pytest.raises(Invalid, match="no researcher account 'typo@lab.example'"):
            studies.load(db, text, "demo.yaml", owner="typo@lab.example")
        with pytest.raises(NotFound):
            studies.versions(db, "demo")
        studies.load(db, text, "demo.yaml", owner="pi@lab.example")
        assert access.require(db, rid, "demo", "owner") == "owner"
        db.dispose()
