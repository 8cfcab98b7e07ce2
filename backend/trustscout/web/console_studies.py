"""Console pages for studies: the list, loading a config, one study, its status, its texts,
the live monitor and test-session previews."""

from __future__ import annotations

import secrets
from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, Form, HTTPException, Request, UploadFile
from fastapi.responses import HTMLResponse, PlainTextResponse, RedirectResponse, Response
from starlette.concurrency import run_in_threadpool

from trustscout.services import console as views
from trustscout.services import participant as flow
from trustscout.services import robot_texts, studies
from trustscout.services.errors import NotFound
from trustscout.settings import PROJECT_ROOT
from trustscout.store import researchers as audit_repo
from trustscout.study.config import ConfigError
from trustscout.study.config.recruitment import PLATFORM_PARAMS
from trustscout.web.console_auth import PREFIX, Changing, Researcher
from trustscout.web.console_render import render

router = APIRouter(prefix=PREFIX, include_in_schema=False)
CONFIG_DIR = PROJECT_ROOT / "experiment_configs"
#: A config (uploaded or pasted) is stored whole or refused: never cut to fit.
MAX_CONFIG_BYTES = 2 << 20
TOO_BIG = ("the config is {size:.1f} MB, over the console's limit of 2 MB ({limit:,} bytes); "
           "shorten it, or load it on the server with the command: trustscout study load FILE")


def _db(request: Request):  # type: ignore[no-untyped-def]
    return request.app.state.db


@router.get("", response_class=HTMLResponse)
async def index(request: Request, user: Researcher) -> Response:
    from trustscout.store import console_reads

    def load() -> list[dict[str, object]]:
        with _db(request).read() as s:
            return console_reads.studies(s)

    return render(request, "index.html", studies=await run_in_threadpool(load), issues=[],
                  loaded=None, yaml_text="", path="", filename="", config_dir=str(CONFIG_DIR))


def _server_file(path: str) -> Path:
    p = (CONFIG_DIR / path).resolve() if not Path(path).is_absolute() else Path(path).resolve()
    if CONFIG_DIR.resolve() not in p.parents or p.suffix not in (".yaml", ".yml"):
        raise ValueError(f"only .yaml files under {CONFIG_DIR} can be loaded from the server")
    return p


def _too_big(size: int) -> str | None:
    return TOO_BIG.format(size=size / (1 << 20), limit=MAX_CONFIG_BYTES) if size > MAX_CONFIG_BYTES else None


# The form parser's limit on a text field is set well above the config limit, so a pasted
# config just over it is refused with the message above, not by the parser.
@router.post("/studies/load", response_class=HTMLResponse, form_limits={"max_part_size": 4 * MAX_CONFIG_BYTES})
async def load(
    request: Request,
    user: Changing,
    config_file: UploadFile | None = None,
    path: Annotated[str, Form(max_length=500)] = "",
    yaml_text: Annotated[str, Form()] = "",
    filename: Annotated[str, Form(max_length=200)] = "",
    activate: Annotated[str, Form(max_length=5)] = "",
) -> Response:
    """Validate and store a config; on errors, show each one in place with the text to fix."""
    text, source = yaml_text, filename or "edited.yaml"
    if config_file is not None and config_file.filename:
        source = Path(config_file.filename).name
        size = config_file.size if config_file.size is not None else len(await config_file.read())
        await config_file.seek(0)
        problem = too_big = _too_big(size)
        if problem is None:
            try:
                text = (await config_file.read()).decode("utf-8")
            except UnicodeDecodeError:
                problem = "the file is not UTF-8 text"
    elif path.strip():
        problem = too_big = None
        try:
            p = _server_file(path.strip())
            text, source = p.read_text("utf-8"), str(p.relative_to(PROJECT_ROOT))
        except (OSError, ValueError) as exc:
            problem = str(exc)
    else:
        problem = too_big = _too_big(len(text.encode("utf-8")))
    if problem is None and not text.strip():
        problem = "choose a file, a server path, or paste the YAML"
    issues: list[object] = []
    loaded = None
    if problem is None:
        try:
            result = await run_in_threadpool(studies.load, _db(request), text, source, bool(activate), user.email)
            loaded = (f"Loaded {result.slug} version {result.number}"
                      + (" (already stored: same content)" if not result.created else "")
                      + (", active." if result.active else "."))
            return RedirectResponse(f"{PREFIX}/studies/{result.slug}", status_code=303)
        except ConfigError as exc:
            issues = list(exc.issues)
    else:
        from trustscout.study.config.loader import Issue

        issues = [Issue(source, (), None, problem)]
    from trustscout.store import console_reads

    def listing() -> list[dict[str, object]]:
        with _db(request).read() as s:
            return console_reads.studies(s)

    return render(request, "index.html", status_code=413 if too_big else 422, studies=await run_in_threadpool(listing),
                  issues=issues, loaded=loaded, yaml_text="" if too_big else text, path=path, filename=source,
                  config_dir=str(CONFIG_DIR))


@router.get("/studies/{slug}", response_class=HTMLResponse)
async def study_page(request: Request, slug: str, user: Researcher) -> Response:
    db = _db(request)
    view = await run_in_threadpool(views.study_view, db, slug)
    counts = await run_in_threadpool(views.condition_counts, db, slug, view)
    table = await run_in_threadpool(views.flow, db, slug)
    base = str(request.base_url).rstrip("/")
    return render(request, "study.html", view=view, counts=counts, columns=views.COUNT_COLUMNS,
                  links=views.links(base, slug, view.config), flow=table)


@router.post("/studies/{slug}/status")
async def set_status(
    request: Request, slug: str, user: Changing,
    action: Annotated[str, Form(max_length=20)] = "",
    version: Annotated[int | None, Form()] = None,
) -> Response:
    db = _db(request)
    if action == "activate":
        await run_in_threadpool(studies.activate, db, slug, version, user.email)
    elif action in ("pause", "close"):
        await run_in_threadpool(studies.set_status, db, slug, {"pause": "paused", "close": "closed"}[action], user.email)
    else:
        raise HTTPException(422, "action must be activate, pause or close")
    return RedirectResponse(f"{PREFIX}/studies/{slug}", status_code=303)


@router.get("/studies/{slug}/texts.txt")
async def texts(request: Request, slug: str, user: Researcher) -> Response:
    view = await run_in_threadpool(views.study_view, _db(request), slug)
    if view.config is None:
        raise NotFound(f"study {slug!r} has no config")
    body = await run_in_threadpool(robot_texts.all_texts, view.config)
    return PlainTextResponse(body, headers={"Content-Disposition": f'attachment; filename="{slug}-texts.txt"',
                                            "Cache-Control": "no-store"})


@router.get("/studies/{slug}/monitor", response_class=HTMLResponse)
async def monitor_page(request: Request, slug: str, user: Researcher) -> Response:
    data = await run_in_threadpool(views.monitor, _db(request), slug)
    return render(request, "monitor.html", slug=slug, data=data)


@router.post("/studies/{slug}/preview")
async def preview(
    request: Request, slug: str, user: Changing, condition: Annotated[str, Form(max_length=300)] = "",
) -> Response:
    """Start a test session in ``condition`` and open it in the participant pages.

    The session is created here (flagged ``test``, the condition forced) under a one-off
    recruitment id; the participant page, opened with that id, resumes exactly this session.
    """
    db = _db(request)
    view = await run_in_threadpool(views.study_view, db, slug)
    platform = view.config.recruitment.platform if view.config else "any"
    param = PLATFORM_PARAMS["label" if platform == "any" else platform][0]
    ident = f"preview-{secrets.token_hex(8)}"
    await run_in_threadpool(flow.arrive, db, slug, {param: ident}, {}, True, False, condition)

    def note() -> None:
        with db.write() as s:
            audit_repo.audit(s, user.email, "preview.start", slug, {"condition": condition})

    await run_in_threadpool(note)
    return RedirectResponse(f"/s/{slug}?{param}={ident}", status_code=303)
