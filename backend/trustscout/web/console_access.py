"""The study-role dependencies every console and researcher-API route under
``/studies/{slug}`` declares: ``Viewer``, ``Analyst``, ``Owner`` (reads) and ``OwnerForm``
(state-changing, CSRF-checked).  Each runs the one check, ``services.access.require``:
no role in the study → 404 exactly as for a study that does not exist; a lower role → 403.
The authorisation matrix test (tests/web/test_console_access.py) walks the route table.

No ``from __future__ import annotations`` here: FastAPI reads the dependency's annotations at
run time, and ``Depends(base)`` names a variable local to ``needs``.
"""

from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Request
from starlette.concurrency import run_in_threadpool

from trustscout.services import access
from trustscout.services.researchers import ConsoleUser
from trustscout.web.console_auth import console_user, csrf_user


@dataclass(frozen=True)
class StudyUser(ConsoleUser):
    """The logged-in researcher with their effective role in the route's study
    (``viewer`` | ``analyst`` | ``owner`` | ``admin``)."""

    role: str = ""


def needs(role: str, changing: bool = False) -> Callable[..., Awaitable[StudyUser]]:
    base = csrf_user if changing else console_user

    async def dependency(request: Request, slug: str,
                         user: Annotated[ConsoleUser, Depends(base)]) -> StudyUser:
        held = await run_in_threadpool(access.require, request.app.state.db, user.researcher_id, slug, role)
        request.state.study_role = held
        return StudyUser(user.researcher_id, user.email, user.session_id, user.csrf, held)

    dependency.__name__ = f"needs_{role}{'_csrf' if changing else ''}"
    return dependency


Viewer = Annotated[StudyUser, Depends(needs("viewer"))]
Analyst = Annotated[StudyUser, Depends(needs("analyst"))]
Owner = Annotated[StudyUser, Depends(needs("owner"))]
OwnerForm = Annotated[StudyUser, Depends(needs("owner", changing=True))]
