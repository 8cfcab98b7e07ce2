"""Researcher-only JSON (``/api/v1/researcher``): the live monitor's data and the study list.

Authenticated by the console session cookie only (a participant's bearer token opens
nothing here); reads only, so no CSRF token is needed (SameSite=Strict keeps the cookie
off cross-site requests as well).
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from starlette.concurrency import run_in_threadpool

from trustscout.api.strict_json import StrictJSONRoute
from trustscout.services import console as views
from trustscout.store import console_reads
from trustscout.web.console_auth import Researcher

router = APIRouter(prefix="/api/v1/researcher", tags=["researcher"], route_class=StrictJSONRoute)


@router.get("/studies")
async def study_list(request: Request, user: Researcher) -> list[dict[str, Any]]:
    def load() -> list[dict[str, Any]]:
        with request.app.state.db.read() as s:
            return console_reads.studies(s)

    return await run_in_threadpool(load)


@router.get("/studies/{slug}/monitor")
async def monitor(request: Request, slug: str, user: Researcher) -> dict[str, Any]:
    """Sessions in progress: step kind and seq, mission and building, last activity, idle flag."""
    return await run_in_threadpool(views.monitor, request.app.state.db, slug)
