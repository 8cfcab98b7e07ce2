"""``trustscout replay`` checks every text the participant read, named by session id or code.

A model-free, acknowledging variant of ``rl_transparency.yaml`` (it shows ``data``, answers
``learned_update`` on demand and, after an error, acknowledges, promises and says what it
learned) is played through a real server on SQLite and PostgreSQL by a teammate who always
does the contrary of the advice (so the robot errs and speaks after outcomes).  Each stored
text column is then edited in turn: the replay must name the building and the text.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from typing import Any

import httpx
import pytest
import yaml
from sqlalchemy import select

from tests.integration.conftest import DB_KINDS
from tests.integration.test_learning_sessions import contrary, play, variant
from tests.support.databases import ROOT, fresh_database, load_config
from trustscout.store.database import Database
from trustscout.store.models import Encounter, Participant, Question, Session

CFG = variant("mf_replay_texts", "mf_data_ack")


@pytest.fixture(scope="module", params=DB_KINDS)
def db_url(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    with fresh_database(request.param, tmp_path_factory.mktemp("db")) as url:
        load_config(url, yaml.safe_dump(CFG, sort_keys=False))
        yield url


def _replay(db_url: str, ref: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "trustscout.cli", "replay", ref],
                          env={**os.environ, "DATABASE_URL": db_url}, capture_output=True, text=True,
                          timeout=120, cwd=ROOT)


def _edit(text: str) -> str:
    return text + " Trust me."


EDITS: dict[str, Callable[[Encounter], None]] = {
    "shown_text": lambda e: setattr(e, "shown_text", _edit(e.shown_text)),
    "shown_texts": lambda e: setattr(e, "shown_texts", [_edit(e.shown_texts[0]), *e.shown_texts[1:]]),
    "on_demand": lambda e: setattr(e, "on_demand", {k: _edit(v) for k, v in e.on_demand.items()}),
    "after_texts": lambda e: setattr(e, "after_texts", [_edit(e.after_texts[0]), *e.after_texts[1:]]),
}


def test_replay_names_the_building_and_the_text_whenever_a_stored_text_is_edited(
    server: Any, db_url: str
) -> None:
    with httpx.Client(base_url=server.url, timeout=60) as c:  # type: ignore[attr-defined]
        played = play(c, "mf_replay_texts", "texts-edited", contrary, db_url)
    db = Database(db_url)
    try:
        with db.read() as s:
            code = s.scalar(select(Participant.code).join(Session, Session.participant_id == Participant.id)
                            .where(Session.id == played.session_id))
            encs = list(s.scalars(select(Encounter).where(Encounter.session_id == played.session_id)
                                  .order_by(Encounter.trial_index)))
            # a real building where the robot erred, so every text column holds something
            target = next(e for e in encs if not e.practice and e.after_texts and e.shown_texts and e.on_demand)
            asked = s.scalar(select(Question).where(Question.session_id == played.session_id))
            assert asked is not None  # the player asked learned_update at every real building
            target_id, name, trial = target.id, target.building_name, target.trial_index
            asked_id = asked.id
            asked_enc = next(e for e in encs if e.id == asked.encounter_id)
        assert code is not None
        clean = _replay(db_url, code)  # by participant code
        assert clean.returncode == 0, clean.stdout + clean.stderr
        assert "no difference" in clean.stdout
        for column, edit in EDITS.items():
            with db.write() as s:
                enc = s.get(Encounter, target_id)
                assert enc is not None
                original = getattr(enc, column)
                edit(enc)
            bad = _replay(db_url, str(played.session_id) if column != "after_texts" else code)
            with db.write() as s:
                enc = s.get(Encounter, target_id)
                assert enc is not None
                setattr(enc, column, original)
            assert bad.returncode == 1, (column, bad.stdout, bad.stderr)
            assert f"trial {trial} ({name})" in bad.stdout and f"{column} differs" in bad.stdout, bad.stdout
        with db.write() as s:  # the answer the participant read when asking on demand
            q = s.get(Question, asked_id)
            assert q is not None
            q.answer = _edit(q.answer)
        bad = _replay(db_url, code)
        assert bad.returncode == 1, bad.stdout + bad.stderr
        assert f"({asked_enc.building_name}) on-demand answer" in bad.stdout
        assert "learned_update differs" in bad.stdout and "Trust me." in bad.stdout
    finally:
        db.dispose()


def test_replay_of_an_unknown_code_is_a_clear_error(db_url: str) -> None:
    r = _replay(db_url, "PNOSUCHONE")
    assert r.returncode == 2 and "no session or participant code 'PNOSUCHONE'" in r.stderr
