"""Console sessions of researchers (server-side, so logging out really ends them)."""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import ForeignKey, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from trustscout.store.base import Base, utcnow


class ResearcherSession(Base):
    """One login: the cookie's SHA-256 (never the cookie), its CSRF token and lifetime."""

    __tablename__ = "researcher_session"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    researcher_id: Mapped[int] = mapped_column(Integer, ForeignKey("researcher.id"), index=True)
    token_hash: Mapped[str] = mapped_column(String(64), unique=True)
    csrf_token: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    expires_at: Mapped[datetime]
    revoked_at: Mapped[datetime | None] = mapped_column(nullable=True)


class LoginThrottle(Base):
    """Failed-login counters of emails that belong to no researcher, so a login to an unknown
    email slows down and locks exactly like one to a known account (the answers cannot tell
    which emails have accounts).  Known accounts keep theirs on the researcher row."""

    __tablename__ = "login_throttle"

    #: The email as typed, trimmed and lower-cased (``researcher.email`` is matched the same way).
    email: Mapped[str] = mapped_column(String(320), primary_key=True)
    failed_logins: Mapped[int] = mapped_column(Integer, default=0)
    locked_until: Mapped[datetime | None] = mapped_column(nullable=True)
    last_failed_at: Mapped[datetime | None] = mapped_column(nullable=True)
