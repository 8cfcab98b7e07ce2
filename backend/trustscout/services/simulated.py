"""What a researcher may learn about the study's simulated and test sessions: each bot's
condition, by the label it arrived with (``trustscout simulate`` reports per condition).

Only sessions flagged ``simulated`` or ``test`` (flags that only a signed preview token can
set) are read; a real participant's session is never part of the answer, whatever its label.
"""

from __future__ import annotations

from trustscout.services.errors import NotFound
from trustscout.store import console_reads, repo
from trustscout.store.database import Database


def conditions(db: Database, slug: str) -> dict[str, str]:
    """Bot label → cell id of its (latest) session's condition."""
    with db.read() as s:
        study = repo.study_by_slug(s, slug)
        if study is None:
            raise NotFound(f"no study {slug!r}")
        return console_reads.flagged_conditions(s, study.id)
