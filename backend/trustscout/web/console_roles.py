"""Console form for a study's owners: give a researcher a role in the study, or remove it."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Form, Request
from fastapi.responses import RedirectResponse, Response
from starlette.concurrency import run_in_threadpool

from trustscout.services import access
from trustscout.services.errors import Invalid
from trustscout.web.console_access import OwnerForm
from trustscout.web.console_auth import PREFIX
from trustscout.web.console_render import render

router = APIRouter(prefix=PREFIX, include_in_schema=False)


@router.post("/studies/{slug}/roles")
async def set_role(
    request: Request, slug: str, user: OwnerForm,
    email: Annotated[str, Form(max_length=320)] = "",
    role: Annotated[str, Form(max_length=20)] = "",
) -> Response:
    """``role`` = owner | analyst | viewer, or ``remove``.  The study's only owner cannot be
    demoted or removed here (a site admin can, from the command line)."""
    db = request.app.state.db
    try:
        if role == "remove":
            await run_in_threadpool(access.revoke, db, email, slug, user.email, True)
        else:
            await run_in_threadpool(access.grant, db, email, slug, role, user.email, True)
    except Invalid as exc:
        return render(request, "message.html", status_code=422, title="Role not changed", warning=True,
                      back=f"{PREFIX}/studies/{slug}#roles", message="; ".join(m for _, m in exc.problems))
    return RedirectResponse(f"{PREFIX}/studies/{slug}#roles", status_code=303)
