"""Dependencies routes declare: the database, the settings, the participant's token.

All ``async``: FastAPI runs a plain ``def`` dependency on a worker thread, a hop that cost
more than these lookups themselves.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Header, Request

from trustscout.services.errors import NotFound
from trustscout.settings import Settings
from trustscout.store.database import Database


async def get_db(request: Request) -> Database:
    db: Database = request.app.state.db
    return db


async def app_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


async def bearer_token(authorization: Annotated[str | None, Header()] = None) -> str:
    """The participant's token; a missing or malformed header is an unknown session (404)."""
    if not authorization or not authorization.lower().startswith("bearer "):
        raise NotFound("unknown session")
    token = authorization[7:].strip()
    if not token or len(token) > 200:
        raise NotFound("unknown session")
    return token


DbDep = Annotated[Database, Depends(get_db)]
TokenDep = Annotated[str, Depends(bearer_token)]
SettingsDep = Annotated[Settings, Depends(app_settings)]
