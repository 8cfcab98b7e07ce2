"""Loading study configs as immutable versions, and activating them.

A version's content hash is the SHA-256 of the parsed config's canonical JSON, so loading
the same content twice (even reformatted) creates no new version.  An active study keeps
its version until a researcher activates another; participants keep theirs for good.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from trustscout.domain.canonical import digest
from trustscout.services import access
from trustscout.services.errors import Forbidden, Invalid, NotFound
from trustscout.store import repo
from trustscout.store.base import utcnow
from trustscout.store.database import Database
from trustscout.store.models import AuditLog, Condition, Researcher, Study, StudyVersion
from trustscout.study.conditions import cells
from trustscout.study.config import parse_text
from trustscout.study.versions import config_for

STATUSES = ("draft", "active", "paused", "closed")


@dataclass(frozen=True)
class Loaded:
    slug: str
    number: int
    content_hash: str
    created: bool
    active: bool


def config_json(text: str, filename: str) -> tuple[dict[str, Any], str, str]:
    """Parse and validate (raises ``ConfigError``); the JSON, its hash and the slug."""
    cfg = parse_text(text, filename)
    data = cfg.model_dump(mode="json")
    return data, digest(data), cfg.slug


def load(db: Database, text: str, source: str = "", activate: bool = False,
         actor: str = "cli", owner: str | None = None, researcher_id: int | None = None) -> Loaded:
    """Store ``text`` as a version of its study.  ``owner`` (an email, from the command line)
    becomes an owner of the study.  ``researcher_id`` (the console's uploader) becomes the
    owner of a new study, and must be an owner (or site admin) of an existing one."""
    data, content_hash, slug = config_json(text, source or "<config>")
    now = utcnow()
    with db.write() as s:
        study = repo.study_by_slug(s, slug)
        if study is not None and researcher_id is not None:
            try:
                access.require_in(s, researcher_id, slug, "owner")
            except (NotFound, Forbidden):
                raise Invalid([(("slug",), f"the slug {slug!r} is taken by a study you are not an owner of; "
                                           "choose another slug, or ask its owners to load this version")]) from None
        new = study is None
        if study is None:
            study = Study(slug=slug, title=str(data["title"]), status="draft", created_at=now)
            s.add(study)
            s.flush()
        if owner is not None:
            access.grant_in(s, study, access.researcher_in(s, owner), "owner", actor, reason="study load --owner")
        elif new and researcher_id is not None:
            uploader = s.get(Researcher, researcher_id)
            if uploader is not None:
                access.grant_in(s, study, uploader, "owner", actor, reason="uploaded the study")
        version = repo.version_by_hash(s, study.id, content_hash)
        created = version is None
        if version is None:
            number = 1 + max((v.number for v in repo.versions(s, study.id)), default=0)
            version = StudyVersion(study_id=study.id, number=number, content_hash=content_hash,
                                   config_text=text, config_json=data, source=source,
                                   world_seed=int(data["world_seed"]), created_at=now)
            s.add(version)
            s.flush()
            cfg, _ = config_for(content_hash, data)
            for cell in cells(cfg):
                s.add(Condition(study_version_id=version.id, cell_id=cell.id, factors=cell.factors()))
            s.add(AuditLog(at=now, actor=actor, action="study.load", target=slug,
                           details={"version": number, "hash": content_hash, "source": source}))
        if activate:
            _activate(s, study, version, actor)
        return Loaded(slug, version.number, content_hash, created,
                      study.status == "active" and study.active_version_id == version.id)


def _activate(s: Any, study: Study, version: StudyVersion, actor: str) -> None:
    if study.active_version_id == version.id and study.status == "active":
        return
    study.active_version_id = version.id
    study.status = "active"
    study.title = str(version.config_json["title"])
    s.add(AuditLog(actor=actor, action="study.activate", target=study.slug,
                   details={"version": version.number}))


def activate(db: Database, slug: str, number: int | None = None, actor: str = "cli") -> int:
    with db.write() as s:
        study = repo.study_by_slug(s, slug)
        if study is None:
            raise NotFound(f"no study {slug!r}")
        versions = repo.versions(s, study.id)
        chosen = versions[-1] if number is None else next((v for v in versions if v.number == number), None)
        if chosen is None:
            raise NotFound(f"study {slug!r} has no version {number}")
        _activate(s, study, chosen, actor)
        return chosen.number


def set_status(db: Database, slug: str, status: str, actor: str = "cli") -> None:
    if status not in STATUSES:
        raise ValueError(f"status must be one of {', '.join(STATUSES)}")
    with db.write() as s:
        study = repo.study_by_slug(s, slug)
        if study is None:
            raise NotFound(f"no study {slug!r}")
        study.status = status
        s.add(AuditLog(actor=actor, action="study.status", target=slug, details={"status": status}))


def versions(db: Database, slug: str) -> list[dict[str, Any]]:
    with db.read() as s:
        study = repo.study_by_slug(s, slug)
        if study is None:
            raise NotFound(f"no study {slug!r}")
        return [{"number": v.number, "content_hash": v.content_hash, "source": v.source,
                 "created_at": v.created_at.isoformat(), "world_seed": v.world_seed,
                 "active": study.active_version_id == v.id and study.status == "active"}
                for v in repo.versions(s, study.id)]


def public_info(db: Database, slug: str) -> dict[str, Any]:
    with db.read() as s:
        study = repo.study_by_slug(s, slug)
        if study is None or study.status != "active" or study.active_version_id is None:
            raise NotFound(f"no active study {slug!r}")
        v = repo.version(s, study.active_version_id)
        cfg, _ = config_for(v.content_hash, lambda: v.config_json)
        ms = cfg.eligibility.min_screen
        return {"slug": slug, "title": cfg.title, "language": cfg.language,
                "min_screen": ms.model_dump() if ms else None, "accepting": True}
