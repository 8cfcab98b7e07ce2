"""Who may do what in which study: roles, the one authorisation check, grants (audited).

Roles, each including the ones below it:

- ``viewer``: the study list and the live monitor;
- ``analyst``: everything read-only (study page, participants and timelines, summary and
  plots, explorer, every text) plus the research-archive download;
- ``owner``: also activating, pausing, closing, loading new versions, test previews,
  payments lists (identified), deleting/anonymising participants, granting and revoking roles.

A *site admin* (``researcher.is_admin``) acts as an owner of every study, including those
loaded from the command line without ``--owner``.  The first account created on a database
is made site admin (so the first-run path — create an account, log in, see the demo — still
works); others only with ``trustscout researcher create --admin``.

A study in which a researcher holds no role looks exactly like a study that does not exist
(404, same message); a role too low for the action is refused with 403 and says which role
it needs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session as Db

from trustscout.services.errors import Forbidden, Invalid, NotFound
from trustscout.store import repo
from trustscout.store import researchers as people
from trustscout.store import roles as store
from trustscout.store.base import utcnow
from trustscout.store.database import Database
from trustscout.store.models import Researcher, Study, StudyRole

ROLES = ("owner", "analyst", "viewer")
#: What a study config's slug may be (study.config.base.Slug).
SLUG = re.compile(r"^[a-z0-9][a-z0-9_]{0,63}$")
RANK = {"viewer": 1, "analyst": 2, "owner": 3, "admin": 4}


def _role_text() -> str:
    return ", ".join(ROLES)


def effective_role(s: Db, researcher: Researcher, study: Study) -> str | None:
    """``admin`` for a site admin, else the researcher's role in the study (or None)."""
    if researcher.is_admin:
        return "admin"
    found = store.role_of(s, study.id, researcher.id)
    return found.role if found else None


def require_in(s: Db, researcher_id: int, slug: str, need: str) -> str:
    """The one check, inside a transaction: the researcher's effective role in ``slug`` if it
    is at least ``need``; NotFound when they hold none, Forbidden when it is too low."""
    if need not in RANK:
        raise ValueError(f"unknown role {need!r}")
    if not SLUG.match(slug):  # cannot name a study (and a NUL byte would upset PostgreSQL)
        raise NotFound(f"no study {slug!r}")
    study = repo.study_by_slug(s, slug)
    researcher = s.get(Researcher, researcher_id)
    role = effective_role(s, researcher, study) if study is not None and researcher is not None else None
    if role is None:
        raise NotFound(f"no study {slug!r}")
    if RANK[role] < RANK[need]:
        raise Forbidden(f"your role in study {slug!r} is {role}; this needs {need} (ask one of its owners)")
    return role


def require(db: Database, researcher_id: int, slug: str, need: str) -> str:
    with db.read() as s:
        return require_in(s, researcher_id, slug, need)


def is_admin(db: Database, researcher_id: int) -> bool:
    with db.read() as s:
        r = s.get(Researcher, researcher_id)
        return bool(r is not None and r.is_admin)


def visible_roles(s: Db, researcher_id: int) -> dict[int, str] | None:
    """study id → role for the studies the researcher may see; None = every study (admin)."""
    r = s.get(Researcher, researcher_id)
    if r is None:
        return {}
    if r.is_admin:
        return None
    return store.roles_of_researcher(s, researcher_id)


def studies_for(db: Database, researcher_id: int) -> list[dict[str, Any]]:
    """The console's study list, only the studies the researcher may see, each with their role."""
    from trustscout.store import console_reads

    with db.read() as s:
        seen = visible_roles(s, researcher_id)
        rows = console_reads.studies(s)
        ids = store.study_ids(s)
    out = []
    for row in rows:
        sid = ids.get(row["slug"])
        if seen is None:
            out.append({**row, "role": "admin"})
        elif sid in seen:
            out.append({**row, "role": seen[sid]})
    return out


def audit_scope(db: Database, researcher_id: int) -> tuple[list[str] | None, str]:
    """What of the audit log a researcher sees: entries about the studies where they are
    analyst or owner, and their own actions (None = everything, for a site admin)."""
    with db.read() as s:
        r = s.get(Researcher, researcher_id)
        if r is None:
            return [], ""
        if r.is_admin:
            return None, r.email
        seen = store.roles_of_researcher(s, researcher_id)
        slugs = [slug for slug, sid in store.study_ids(s).items()
                 if sid in seen and RANK[seen[sid]] >= RANK["analyst"]]
        return slugs, r.email


@dataclass(frozen=True)
class Member:
    email: str
    role: str
    granted_by: str
    granted_at: str


def members(db: Database, slug: str) -> list[Member]:
    with db.read() as s:
        study = repo.study_by_slug(s, slug)
        if study is None:
            raise NotFound(f"no study {slug!r}")
        return [Member(r.email, g.role, g.granted_by, g.granted_at.isoformat()[:16].replace("T", " "))
                for g, r in store.members(s, study.id)]


def all_grants(db: Database) -> list[tuple[str, str, str]]:
    with db.read() as s:
        return store.all_roles(s)


def researcher_in(s: Db, email: str) -> Researcher:
    r = people.by_email(s, email.strip()) if "\x00" not in email else None
    if r is None:
        raise Invalid([(("email",), f"no researcher account {email.strip()!r} (create it with "
                                    "`trustscout researcher create`)")])
    return r


def _study(s: Db, slug: str) -> Study:
    study = repo.study_by_slug(s, slug) if SLUG.match(slug) else None
    if study is None:
        raise NotFound(f"no study {slug!r}")
    return study


def grant_in(s: Db, study: Study, researcher: Researcher, role: str, actor: str,
             keep_an_owner: bool = False, reason: str = "") -> str | None:
    """Give ``researcher`` ``role`` in ``study`` (replacing any other); audited.  Returns the
    previous role.  ``keep_an_owner`` refuses to demote the study's only owner."""
    if role not in ROLES:
        raise Invalid([(("role",), f"unknown role {role!r}; roles: {_role_text()}")])
    found = store.role_of(s, study.id, researcher.id)
    previous = found.role if found else None
    if previous == role:
        return previous
    if keep_an_owner and previous == "owner" and store.owner_count(s, study.id) == 1:
        raise Invalid([(("role",), f"{researcher.email} is the only owner of {study.slug!r}; "
                                   "make someone else owner first")])
    if found is None:
        s.add(StudyRole(study_id=study.id, researcher_id=researcher.id, role=role, granted_by=actor,
                        granted_at=utcnow()))
    else:
        found.role, found.granted_by, found.granted_at = role, actor, utcnow()
    details: dict[str, Any] = {"researcher": researcher.email, "role": role, "previous": previous}
    if reason:
        details["reason"] = reason
    people.audit(s, actor, "role.grant", study.slug, details)
    return previous


def grant(db: Database, email: str, slug: str, role: str, actor: str = "cli",
          keep_an_owner: bool = False) -> str | None:
    role = role.strip().lower()
    if role not in ROLES:
        raise Invalid([(("role",), f"unknown role {role!r}; roles: {_role_text()}")])
    with db.write() as s:
        study = _study(s, slug)
        return grant_in(s, study, researcher_in(s, email), role, actor, keep_an_owner)


def revoke(db: Database, email: str, slug: str, actor: str = "cli", keep_an_owner: bool = False) -> str:
    """Remove the researcher's role in the study (audited); returns the role they had."""
    with db.write() as s:
        study = _study(s, slug)
        researcher = researcher_in(s, email)
        found = store.role_of(s, study.id, researcher.id)
        if found is None:
            raise Invalid([(("email",), f"{researcher.email} has no role in {slug!r}")])
        if keep_an_owner and found.role == "owner" and store.owner_count(s, study.id) == 1:
            raise Invalid([(("email",), f"{researcher.email} is the only owner of {slug!r}; "
                                        "make someone else owner first")])
        previous = found.role
        s.delete(found)
        people.audit(s, actor, "role.revoke", slug, {"researcher": researcher.email, "previous": previous})
        return previous


def set_admin(db: Database, email: str, admin: bool, actor: str = "cli") -> None:
    with db.write() as s:
        r = researcher_in(s, email)
        if r.is_admin != admin:
            r.is_admin = admin
            people.audit(s, actor, "researcher.admin" if admin else "researcher.admin_revoked", r.email)


def admins(db: Database) -> list[str]:
    with db.read() as s:
        return store.admin_emails(s)
