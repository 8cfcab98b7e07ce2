"""Console pages for participants: the list, one participant's timeline, delete/anonymise."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import APIRouter, Form, HTTPException, Request
from fastapi.responses import HTMLResponse, Response
from starlette.concurrency import run_in_threadpool

from trustscout.services import console as views
from trustscout.services import privacy
from trustscout.signing import server_key
from trustscout.web.console_access import Analyst, OwnerForm
from trustscout.web.console_auth import PREFIX
from trustscout.web.console_render import render

router = APIRouter(prefix=PREFIX, include_in_schema=False)


@router.get("/studies/{slug}/participants", response_class=HTMLResponse)
async def participants(request: Request, slug: str, user: Analyst) -> Response:
    rows = await run_in_threadpool(views.participant_list, request.app.state.db, slug)
    return render(request, "participants.html", slug=slug, rows=rows)


@router.get("/studies/{slug}/participants/{code}", response_class=HTMLResponse)
async def timeline(request: Request, slug: str, code: str, user: Analyst) -> Response:
    data = await run_in_threadpool(views.timeline, request.app.state.db, slug, code)
    return render(request, "timeline.html", slug=slug, t=data)


def _erase(request: Request, slug: str, ref: str, action: str, actor: str) -> dict[str, object]:
    """``ref``: a recruitment id or a participant code."""
    db = request.app.state.db
    key = server_key(request.app.state.settings)
    if action == "delete":
        return privacy.delete_participant(db, slug, ref, actor, key)
    if action == "anonymise":
        return privacy.anonymise_participant(db, slug, ref, actor, key)
    raise HTTPException(422, "action must be delete or anonymise")


@router.post("/studies/{slug}/erase", response_class=HTMLResponse)
async def erase(
    request: Request, slug: str, user: OwnerForm,
    external_id: Annotated[str, Form(max_length=200)] = "",
    confirm: Annotated[str, Form(max_length=200)] = "",
    action: Annotated[str, Form(max_length=20)] = "",
) -> Response:
    """Delete or anonymise by recruitment id; the id must be typed twice (confirmation)."""
    if not external_id or not hmac.compare_digest(external_id.encode(), confirm.encode()):
        raise HTTPException(422, "type the recruitment id twice, identically, to confirm")
    done = await run_in_threadpool(_erase, request, slug, external_id.strip(), action, user.email)
    verb = "deleted" if action == "delete" else "anonymised"
    return render(request, "message.html", title="Done", warning=False, back=f"{PREFIX}/studies/{slug}",
                  message=f"Participant {done['participant']} {verb}; the audit log records the request.")


@router.post("/studies/{slug}/participants/{code}/erase", response_class=HTMLResponse)
async def erase_by_code(
    request: Request, slug: str, code: str, user: OwnerForm,
    confirm: Annotated[str, Form(max_length=200)] = "",
    action: Annotated[str, Form(max_length=20)] = "",
) -> Response:
    """From the timeline: confirm by typing the participant code."""
    if confirm.strip() != code:
        raise HTTPException(422, f"type the participant code {code} to confirm")
    await run_in_threadpool(_erase, request, slug, code, action, user.email)
    verb = "deleted" if action == "delete" else "anonymised"
    return render(request, "message.html", title="Done", warning=False, back=f"{PREFIX}/studies/{slug}",
                  message=f"Participant {code} {verb}; the audit log records the request.")
