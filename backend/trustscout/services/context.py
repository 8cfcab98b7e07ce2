"""One participant's request: the open transaction, their session, config, plan and cell."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from datetime import datetime, timedelta

from sqlalchemy.orm import Session as Db

from trustscout.services.configs import cached, config_for
from trustscout.services.errors import NotFound
from trustscout.store import repo
from trustscout.store.base import aware, utcnow
from trustscout.store.models import Condition, Session
from trustscout.study.conditions import find_cell
from trustscout.study.config.design import Cell
from trustscout.study.config.schema import StudyConfig
from trustscout.study.flow import Plan, Position


def token_hash(token: str) -> str:
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


@dataclass
class Ctx:
    db: Db
    sess: Session
    cfg: StudyConfig
    plan: Plan
    cell: Cell | None
    now: datetime

    @property
    def pos(self) -> Position:
        return Position.from_json(self.sess.position)

    def factors(self) -> dict[str, str]:
        if self.cell is None:
            return {}
        return {**self.cell.factors(), "condition": self.cell.id}

    def idle_expired(self) -> bool:
        if self.sess.status != "in_progress":
            return False
        limit = timedelta(minutes=self.cfg.flow.idle_timeout_minutes)
        last = aware(self.sess.last_activity_at)
        return last is not None and self.now - last > limit


def load(db: Db, sess: Session, now: datetime | None = None) -> Ctx:
    hit = cached(repo.version_hash(db, sess.study_version_id))  # skip decoding config_json
    if hit is None:
        v = repo.version(db, sess.study_version_id)
        hit = config_for(v.content_hash, lambda: v.config_json)
    cfg, plan = hit
    cell = None
    if sess.condition_id is not None:
        cond = db.get(Condition, sess.condition_id)
        assert cond is not None
        cell = find_cell(cfg, cond.cell_id)
    return Ctx(db, sess, cfg, plan, cell, now or utcnow())


def by_token(db: Db, token: str, for_update: bool = False) -> Ctx:
    sess = repo.session_by_token(db, token_hash(token), for_update=for_update)
    if sess is None:
        raise NotFound("unknown session")
    return load(db, sess)

