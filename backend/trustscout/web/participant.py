"""The participant's entry page: ``GET /s/{slug}`` from a recruitment link.

It renders one small shell (study title, language, minimum screen size, interface strings,
asset URLs); everything a participant then sees comes from the participant JSON API, drawn
by the ES modules in ``frontend/static/js``. The recruitment parameters stay in the URL and
are read by the page itself, so this route stores nothing and needs no database write.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from functools import cache
from pathlib import Path
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Request
from fastapi.responses import HTMLResponse
from jinja2 import Environment, FileSystemLoader, StrictUndefined, select_autoescape

FRONTEND = Path(__file__).resolve().parents[3] / "frontend"
TEMPLATES = FRONTEND / "templates"
STATIC = FRONTEND / "static"
STATIC_URL = "/static"
API_BASE = "/api/v1"

#: ``slug`` → the study's public facts (``title``, ``language``, ``min_screen``), or None.
StudyFacts = Callable[[str], Mapping[str, Any] | None]

#: A page must never be framed, and may load only its own assets.
SECURITY_HEADERS = {
    "Content-Security-Policy": (
        "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self'; "
        "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; "
        "frame-ancestors 'none'"
    ),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}

router = APIRouter(include_in_schema=False)


@cache
def _environment() -> Environment:
    return Environment(
        loader=FileSystemLoader(TEMPLATES),
        autoescape=select_autoescape(["html"]),
        undefined=StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )


@cache
def strings(language: str) -> dict[str, Any]:
    """The interface strings shipped for ``language`` (English where a string is missing)."""
    folder = TEMPLATES / "participant" / "strings"
    out: dict[str, Any] = json.loads((folder / "en.json").read_text("utf-8"))
    own = folder / f"{language}.json"
    # Configs may name only shipped languages; versions stored before that check must not
    # make this read a file elsewhere (``../../x``).
    if language != "en" and own.parent == folder and own.is_file():
        out.update(json.loads(own.read_text("utf-8")))
    return out


@cache
def modules() -> tuple[str, ...]:
    """Every ES module, so the shell can preload them all at once (no import waterfall)."""
    return tuple(sorted(p.name for p in (STATIC / "js").glob("*.js")))


def get_study_facts(request: Request) -> StudyFacts:
    """The active study's public facts from the study service (None: no such active study)."""
    from trustscout.services import studies
    from trustscout.services.errors import NotFound

    db = request.app.state.db

    def facts(slug: str) -> Mapping[str, Any] | None:
        try:
            return studies.public_info(db, slug)
        except NotFound:
            return None

    return facts


FactsDep = Annotated[StudyFacts, Depends(get_study_facts)]


def render_shell(slug: str, facts: Mapping[str, Any]) -> str:
    language = str(facts.get("language") or "en")
    words = strings(language)
    config = {
        "slug": slug,
        "api": API_BASE,
        "static": STATIC_URL,
        "language": language,
        "min_screen": facts.get("min_screen"),
        "strings": words,
        "test": False,
    }
    return _environment().get_template("participant/shell.html").render(
        title=facts.get("title") or slug,
        language=language,
        static_url=STATIC_URL,
        modules=modules(),
        strings=words,
        config=config,
    )


@router.get("/s/{slug}", response_class=HTMLResponse)
def participant_page(slug: str, study_facts: FactsDep) -> HTMLResponse:
    facts = study_facts(slug)
    if facts is None:
        page = _environment().get_template("participant/not_found.html").render(
            strings=strings("en"), static_url=STATIC_URL
        )
        return HTMLResponse(page, status_code=404, headers=SECURITY_HEADERS)
    return HTMLResponse(render_shell(slug, facts), headers=SECURITY_HEADERS)
