"""The researcher console under ``/console``: server-rendered pages (Jinja2), one router.

Areas live in their own modules — ``console_auth`` (login, logout, the researcher and CSRF
dependencies), ``console_studies`` (studies, loading, status, texts, monitor, preview),
``console_participants`` (timeline, delete/anonymise), ``console_data`` (export,
payments, summary and plots, explorer, audit log) and ``console_roles`` (who holds which
role in a study).  Every route but the login form depends on a researcher session; every
state-changing one also on the CSRF token; every route of one study on the researcher's
role in it (``console_access``).
"""

from __future__ import annotations

from fastapi import APIRouter

from trustscout.web import (
    console_auth,
    console_data,
    console_participants,
    console_roles,
    console_studies,
)

router = APIRouter()
router.include_router(console_auth.router)
router.include_router(console_studies.router)
router.include_router(console_participants.router)
router.include_router(console_data.router)
router.include_router(console_roles.router)

#: Routes open without a session (the authorisation test checks every other one).
PUBLIC = {("GET", "/console/login"), ("POST", "/console/login")}
