"""What the simulator reads from the database it shares with the server (through ``store``).

The participant API rightly never tells a participant the scoring keys; when ``trustscout
simulate`` runs on the server's own database it reads the active config here (for the
``AnswerKey``).  Each bot's condition comes from ``services.simulated``, locally or through
the researcher API.
"""

from __future__ import annotations

from trustscout.store import repo
from trustscout.store.database import Database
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
