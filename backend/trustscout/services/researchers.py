"""Researcher accounts: creation, login with throttling and lockout, console sessions, logout.

Passwords are hashed with Argon2id (argon2-cffi's ``PasswordHasher`` defaults: the RFC 9106
"second recommended" parameters), rehashed on login when the parameters change.

Failed logins slow down, then lock, using counters in the database (so every app process
behind a proxy sees the same state): the first ``free_attempts`` tries are free; from the
``free_attempts``-th consecutive failure on, each failure makes the next try wait
``base_delay_s · 2^(k−1)`` seconds (k = 1 for that failure, 2 for the next, …; capped at
``max_delay_s``) — with the defaults, after three wrong passwords 2 s, 4 s, 8 s …; at
``lock_after`` failures the account locks for ``lock_minutes``.  While waiting or locked, a
login is refused without checking the password, so guessing cannot go faster than the
policy allows.  Success resets the counter.

An email that belongs to no account is counted the same way (in ``login_throttle``), and
its password is checked against a dummy hash, so neither the answers nor their timing
tell an unknown email from a known one.

A console session is a server-side row: the cookie holds 32 random bytes, the row their
SHA-256, a CSRF token, and an expiry.  Logout revokes the row, so a copied cookie dies with it
(a signed stateless cookie could not be revoked before it expired).
"""

from __future__ import annotations

import hashlib
import re
import secrets
from dataclasses import dataclass
from datetime import datetime, timedelta

from argon2 import PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError

from trustscout.services.errors import Invalid
from trustscout.store import researchers as repo
from trustscout.store import roles
from trustscout.store.base import aware, utcnow
from trustscout.store.database import Database
from trustscout.store.models import Researcher
from trustscout.store.models_console import LoginThrottle, ResearcherSession

MIN_PASSWORD = 10
EMAIL = re.compile(r"^[^@\s]+@[^@\s]+\.[^@\s]+$")
_hasher = PasswordHasher()
#: Verified against when the email is unknown, so both cases take the same time.
_DUMMY = _hasher.hash("not a real password, only for timing")


@dataclass(frozen=True)
class LoginPolicy:
    free_attempts: int = 3
    base_delay_s: float = 2.0
    max_delay_s: float = 60.0
    lock_after: int = 10
    lock_minutes: float = 15.0
    session_hours: float = 12.0

    def wait(self, failures: int) -> timedelta | None:
        """How long the account waits after its ``failures``-th consecutive failure."""
        if failures >= self.lock_after:
            return timedelta(minutes=self.lock_minutes)
        k = failures - self.free_attempts + 1
        if k <= 0:
            return None
        return timedelta(seconds=min(self.base_delay_s * 2 ** (k - 1), self.max_delay_s))


@dataclass(frozen=True)
class Login:
    ok: bool
    token: str = ""
    #: "bad_credentials" | "wait" | "locked"
    reason: str = ""
    retry_after_s: int = 0


@dataclass(frozen=True)
class ConsoleUser:
    researcher_id: int
    email: str
    session_id: int
    csrf: str


def token_hash(token: str) -> str:
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def hash_password(password: str) -> str:
    return _hasher.hash(password)


def create(db: Database, email: str, password: str, actor: str = "cli", admin: bool = False) -> int:
    """A console account.  The first account on a database, and any created with ``admin``,
    is a site admin (sees and manages every study: ``services.access``)."""
    email = email.strip()
    problems: list[tuple[tuple[str | int, ...], str]] = []
    if not EMAIL.match(email):
        problems.append((("email",), f"{email!r} is not an email address"))
    if len(password) < MIN_PASSWORD:
        problems.append((("password",), f"the password needs at least {MIN_PASSWORD} characters"))
    if problems:
        raise Invalid(problems)
    with db.write() as s:
        if repo.by_email(s, email) is not None:
            raise Invalid([(("email",), f"a researcher {email!r} already exists")])
        admin = admin or roles.researcher_count(s) == 0
        r = Researcher(email=email, password_hash=hash_password(password), failed_logins=0, is_admin=admin)
        s.add(r)
        s.flush()
        repo.audit(s, actor, "researcher.create", email, {"admin": admin})
        return r.id


def authenticate(db: Database, email: str, password: str, policy: LoginPolicy = LoginPolicy(),
                 now: datetime | None = None) -> Login:
    now = now or utcnow()
    typed = email.strip()[:320]
    if "\x00" in typed:  # no account can have it, and PostgreSQL cannot even look it up
        _verify(_DUMMY, password)  # as long as any other wrong login
        return Login(False, reason="bad_credentials")
    with db.write() as s:
        r = repo.by_email(s, typed, for_update=True)
        counter: Researcher | LoginThrottle = r if r is not None else repo.throttle(s, typed.lower())
        until = aware(counter.locked_until)
        if until is not None and until > now:
            locked = counter.failed_logins >= policy.lock_after
            return Login(False, reason="locked" if locked else "wait",
                         retry_after_s=max(1, int((until - now).total_seconds() + 0.999)))
        # An unknown email still costs one Argon2 verification, so it takes as long.
        right = _verify(r.password_hash if r is not None else _DUMMY, password) and r is not None
        if not right or r is None:
            counter.failed_logins += 1
            wait = policy.wait(counter.failed_logins)
            counter.locked_until = now + wait if wait else None
            actor = r.email if r is not None else typed
            details: dict[str, object] = {"failures": counter.failed_logins}
            if isinstance(counter, LoginThrottle):
                counter.last_failed_at = now
                details["reason"] = "unknown"
            repo.audit(s, actor, "login.failed", "console", details, at=now)
            if counter.failed_logins >= policy.lock_after:
                repo.audit(s, actor, "login.locked", "console", {"minutes": policy.lock_minutes}, at=now)
            return Login(False, reason="bad_credentials")
        if _hasher.check_needs_rehash(r.password_hash):
            r.password_hash = hash_password(password)
        r.failed_logins, r.locked_until, r.last_login_at = 0, None, now
        token = secrets.token_urlsafe(32)
        s.add(ResearcherSession(
            researcher_id=r.id, token_hash=token_hash(token), csrf_token=secrets.token_urlsafe(32),
            created_at=now, expires_at=now + timedelta(hours=policy.session_hours),
        ))
        repo.audit(s, r.email, "login", "console", at=now)
        return Login(True, token=token)


def _verify(stored: str, password: str) -> bool:
    try:
        return _hasher.verify(stored, password)
    except (VerificationError, InvalidHashError):
        return False


def current(db: Database, token: str | None, now: datetime | None = None) -> ConsoleUser | None:
    """The researcher behind a console cookie, or None (unknown, expired or logged out)."""
    if not token or len(token) > 100:
        return None
    now = now or utcnow()
    with db.read() as s:
        found = repo.session_by_hash(s, token_hash(token))
        if found is None:
            return None
        sess, r = found
        expires = aware(sess.expires_at)
        if sess.revoked_at is not None or expires is None or expires <= now:
            return None
        return ConsoleUser(r.id, r.email, sess.id, sess.csrf_token)


def logout(db: Database, user: ConsoleUser, now: datetime | None = None) -> None:
    now = now or utcnow()
    with db.write() as s:
        sess = s.get(ResearcherSession, user.session_id)
        if sess is not None and sess.revoked_at is None:
            sess.revoked_at = now
            repo.audit(s, user.email, "logout", "console", at=now)
