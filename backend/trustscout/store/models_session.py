"""Participants, identities (apart from research data), sessions, tokens, assignment, steps.

Recruitment ids live only in ``identity`` so that an export can be pseudonymous and one
row's deletion removes the link between a person and their data.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import Boolean, ForeignKey, Index, Integer, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column

from trustscout.store.base import Base, utcnow


class Participant(Base):
    __tablename__ = "participant"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    study_id: Mapped[int] = mapped_column(Integer, ForeignKey("study.id"), index=True)
    #: Study-local pseudonymous code, the only participant id in exports.
    code: Mapped[str] = mapped_column(String(32), unique=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    anonymised_at: Mapped[datetime | None] = mapped_column(nullable=True)


class Identity(Base):
    """A participant's recruitment identity, apart from the research data.

    ``external_id`` and ``params`` hold the plain ids while the link to the person is kept
    (for payments, resuming and scrubbing).  ``id_key`` and ``attempt_key`` are keyed hashes
    (HMAC with the server secret) of the id and of the attempt credential (Prolific's
    ``SESSION_ID``, MTurk's ``assignmentId``): after a declined consent the plain ids are
    cleared and only these remain, so the same person is recognised without being stored.
    ``label`` rows are tags: many participants may share one.
    """

    __tablename__ = "identity"
    __table_args__ = (
        Index("ix_identity_study_id_platform_external_id", "study_id", "platform", "external_id"),
        Index("uq_identity_study_id_platform_id_key", "study_id", "platform", "id_key", unique=True),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    participant_id: Mapped[int] = mapped_column(
        Integer, ForeignKey("participant.id"), unique=True
    )
    study_id: Mapped[int] = mapped_column(Integer, ForeignKey("study.id"))
    platform: Mapped[str] = mapped_column(String(16))
    external_id: Mapped[str | None] = mapped_column(String(200), nullable=True)
    params: Mapped[dict[str, Any]] = mapped_column(default=dict)
    id_key: Mapped[str | None] = mapped_column(String(64), nullable=True)
    attempt_key: Mapped[str | None] = mapped_column(String(64), nullable=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Session(Base):
    __tablename__ = "session"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    participant_id: Mapped[int] = mapped_column(Integer, ForeignKey("participant.id"), index=True)
    study_id: Mapped[int] = mapped_column(Integer, ForeignKey("study.id"), index=True)
    study_version_id: Mapped[int] = mapped_column(Integer, ForeignKey("study_version.id"))
    condition_id: Mapped[int | None] = mapped_column(
        Integer, ForeignKey("condition.id"), nullable=True
    )
    #: in_progress | completed | declined | screened_out | withdrawn | expired
    status: Mapped[str] = mapped_column(String(16), default="in_progress", index=True)
    phase: Mapped[str] = mapped_column(String(24))
    position: Mapped[dict[str, Any]] = mapped_column(default=dict)
    #: The seq the next submission must carry.
    seq: Mapped[int] = mapped_column(Integer, default=1)
    #: The rendered step (a few kB of JSON).  Deferred: a submission replaces it without
    #: reading it, so only the requests that send it back load it.
    current_step: Mapped[dict[str, Any]] = mapped_column(default=dict, deferred=True)
    world_seed: Mapped[int]
    robot_seed: Mapped[int]
    simulated: Mapped[bool] = mapped_column(Boolean, default=False)
    test: Mapped[bool] = mapped_column(Boolean, default=False)
    screen: Mapped[dict[str, Any]] = mapped_column(default=dict)
    flags: Mapped[dict[str, Any]] = mapped_column(default=dict)
    started_at: Mapped[datetime] = mapped_column(default=utcnow)
    last_activity_at: Mapped[datetime] = mapped_column(default=utcnow, index=True)
    ended_at: Mapped[datetime | None] = mapped_column(nullable=True)


class SessionToken(Base):
    """Every token issued for a session (the SHA-256 only); all stay valid."""

    __tablename__ = "session_token"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[int] = mapped_column(Integer, ForeignKey("session.id"), index=True)
    token_hash: Mapped[str] = mapped_column(String(64), unique=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Assignment(Base):
    """The condition a session got, how, and from which inputs (counts, candidates, draw)."""

    __tablename__ = "assignment"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[int] = mapped_column(Integer, ForeignKey("session.id"), unique=True)
    strategy: Mapped[str] = mapped_column(String(16))
    cell_id: Mapped[str] = mapped_column(String(300))
    inputs: Mapped[dict[str, Any]]
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Step(Base):
    """The idempotency log: one row per accepted submission, with the response sent."""

    __tablename__ = "step"
    __table_args__ = (UniqueConstraint("session_id", "seq"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[int] = mapped_column(Integer, ForeignKey("session.id"))
    seq: Mapped[int] = mapped_column(Integer)
    kind: Mapped[str] = mapped_column(String(24))
    payload_hash: Mapped[str] = mapped_column(String(64))
    payload: Mapped[dict[str, Any]]
    response: Mapped[dict[str, Any]]
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Consent(Base):
    __tablename__ = "consent"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[int] = mapped_column(Integer, ForeignKey("session.id"), index=True)
    study_version_id: Mapped[int] = mapped_column(Integer, ForeignKey("study_version.id"))
    accepted: Mapped[bool] = mapped_column(Boolean)
    text_hash: Mapped[str] = mapped_column(String(64))
    at: Mapped[datetime] = mapped_column(default=utcnow)
