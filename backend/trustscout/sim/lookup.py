"""What the simulator reads from the database it shares with the server (through ``store``).

The participant API rightly tells a participant neither their condition nor the scoring
keys; when ``trustscout simulate`` runs on the server's own database it reads them here:
the active config (for the ``AnswerKey``) and each bot's condition (for the summary).
"""

from __future__ import annotations

from collections.abc import Iterable

from trustscout.store import repo
from trustscout.store.database import Database
from trustscout.store.models import Condition
from trustscout.study.config import StudyConfig


def stored_config(database_url: str, slug: str) -> StudyConfig | None:
    db = Database(database_url)
    try:
        with db.read() as s:
            study = repo.study_by_slug(s, slug)
            if study is None or study.active_version_id is None:
                return None
            return StudyConfig.model_validate(repo.version(s, study.active_version_id).config_json)
    finally:
        db.dispose()


def conditions_by_label(database_url: str, slug: str, labels: Iterable[str]) -> dict[str, str]:
    """Bot label (its ``label`` recruitment id) → the cell id of its session's condition."""
    db = Database(database_url)
    out: dict[str, str] = {}
    try:
        with db.read() as s:
            study = repo.study_by_slug(s, slug)
            if study is None:
                return out
            for label in labels:
                ident = repo.label_identity(s, study.id, label)
                session = repo.latest_session(s, ident.participant_id) if ident else None
                cond = s.get(Condition, session.condition_id) if session and session.condition_id else None
                if cond is not None:
                    out[label] = cond.cell_id
    finally:
        db.dispose()
    return out
