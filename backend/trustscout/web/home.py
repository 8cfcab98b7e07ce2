"""The site's front page ``/``: what this server is and where to go.

Participants never start here: they arrive through the study link their recruitment site
gives them (``/s/{slug}``), so the page lists no study and reveals nothing about any.
Researchers follow the link to the console.
"""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse

from trustscout.web.console_render import HEADERS, environment

router = APIRouter(include_in_schema=False)


@router.get("/", response_class=HTMLResponse)
async def home(request: Request) -> HTMLResponse:
    html = environment(request.app.state.settings.templates_dir).get_template("home/index.html").render()
    return HTMLResponse(html, headers=HEADERS)
