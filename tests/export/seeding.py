"""Bulk-seed a study's data straight through the store's tables (no HTTP), for export tests
and ``bench/bench_export.py``.

The rows are internally consistent the way the engine writes them: ``robot_correct`` is
"recommended gear exactly when a threat was there", ``participant_correct`` the same for the
choice, ``followed`` = choice equals recommendation, an injury = a threat entered without gear.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from sqlalchemy import func, insert, select

from trustscout.domain.canonical import digest
from trustscout.store.database import Database
from trustscout.store.models import (
    Assignment,
    Condition,
    Consent,
    Encounter,
    Event,
    Identity,
    LearningUpdate,
    MissionRun,
    Participant,
    Question,
    Session,
    Step,
    Study,
    StudyVersion,
    SurveyResponse,
)
from trustscout.study.conditions import cells
from trustscout.study.config import load_file
from trustscout.study.robot_factory import build_mission

T0 = datetime(2026, 5, 4, 9, 0, tzinfo=UTC)


@dataclass
class Seeded:
    study_id: int
    slug: str
    #: recruitment ids used (must never appear in an archive)
    recruitment_ids: list[str] = field(default_factory=list)
    #: session id → kind ("real" | "simulated" | "test" | "withdrawn")
    kinds: dict[int, str] = field(default_factory=dict)


def _next_id(s: Any, model: Any) -> int:
    return int(s.scalar(select(func.coalesce(func.max(model.id), 0)))) + 1


def seed_study(
    db: Database,
    config: Path,
    participants: int,
    encounters_per: int | None = None,
    *,
    simulated: int = 0,
    test: int = 0,
    withdrawn: int = 0,
    seed: int = 1,
    slug: str | None = None,
) -> Seeded:
    """Create a study (one version) and ``participants`` completed real sessions.

    ``encounters_per`` defaults to the config's buildings (practice included); more are made
    by repeating missions' buildings, so 45 works for any config.
    """
    cfg = load_file(config)
    rng = random.Random(seed)
    data = cfg.model_dump(mode="json")
    missions = cfg.all_missions()
    has_practice = cfg.practice is not None
    n_enc = encounters_per or sum(len(build_mission(cfg, m).buildings) for m in missions)
    real = [i for i in range(len(missions)) if not (has_practice and i == 0)]
    conds = cells(cfg)
    threats = [t.id for t in cfg.threats]
    with db.write() as s:
        study_id = _next_id(s, Study)
        s.execute(insert(Study), [{"id": study_id, "slug": slug or cfg.slug, "title": cfg.title, "status": "active"}])
        vid = _next_id(s, StudyVersion)
        s.execute(insert(StudyVersion), [{
            "id": vid, "study_id": study_id, "number": 1, "content_hash": digest(data),
            "config_text": config.read_text("utf-8"), "config_json": data, "world_seed": cfg.world_seed,
        }])
        s.execute(Study.__table__.update().where(Study.id == study_id).values(active_version_id=vid))
        cid0 = _next_id(s, Condition)
        s.execute(insert(Condition), [
            {"id": cid0 + i, "study_version_id": vid, "cell_id": c.id, "factors": c.factors()}
            for i, c in enumerate(conds)
        ])
        out = Seeded(study_id, slug or cfg.slug)
        pid0, sid0 = _next_id(s, Participant), _next_id(s, Session)
        mr0, e0 = _next_id(s, MissionRun), _next_id(s, Encounter)
        kinds = ["real"] * participants + ["simulated"] * simulated + ["test"] * test + ["withdrawn"] * withdrawn
        rows: dict[Any, list[dict[str, Any]]] = {m: [] for m in (
            Participant, Identity, Session, Assignment, Consent, MissionRun, Encounter, Step,
            SurveyResponse, Event, Question, LearningUpdate)}
        for n, kind in enumerate(kinds):
            pid, sid = pid0 + n, sid0 + n
            out.kinds[sid] = kind
            c_i = n % len(conds)
            start = T0 + timedelta(minutes=n)
            pidtext = f"{rng.getrandbits(96):024x}"
            out.recruitment_ids.append(pidtext)
            rows[Participant].append({"id": pid, "study_id": study_id, "code": f"P{study_id}x{n:05d}"})
            params = {"PROLIFIC_PID": pidtext, "STUDY_ID": f"study{rng.getrandbits(40):010x}", "SESSION_ID": f"sess{rng.getrandbits(40):010x}"}
            out.recruitment_ids += [params["STUDY_ID"], params["SESSION_ID"]]
            rows[Identity].append({"participant_id": pid, "study_id": study_id, "platform": "prolific", "external_id": pidtext, "params": params})
            status = "withdrawn" if kind == "withdrawn" else "completed"
            end = start + timedelta(minutes=20)
            rows[Session].append({
                "id": sid, "participant_id": pid, "study_id": study_id, "study_version_id": vid,
                "condition_id": cid0 + c_i, "status": status, "phase": "completion" if status == "completed" else "withdrawn",
                "seq": 2 * n_enc + 10, "world_seed": cfg.world_seed, "robot_seed": 1000 + n,
                "simulated": kind == "simulated", "test": kind == "test",
                "screen": {"width": 1440, "height": 900}, "started_at": start,
                "last_activity_at": end, "ended_at": end,
            })
            rows[Assignment].append({"session_id": sid, "strategy": "balanced", "cell_id": conds[c_i].id, "inputs": {"counts": {c.id: 0 for c in conds}}})
            rows[Consent].append({"session_id": sid, "study_version_id": vid, "accepted": True, "text_hash": "0" * 64, "at": start})
            seq = 1
            at = start
            for m_i in range(len(missions)):
                rows[MissionRun].append({
                    "id": mr0 + n * len(missions) + m_i, "session_id": sid, "mission_index": m_i,
                    "mission_id": missions[m_i].id, "practice": has_practice and m_i == 0,
                    "levels": conds[c_i].levels_for_mission(max(m_i - int(has_practice), 0)),
                    "robot_seed": 1000 + n, "robot_state": {}, "start_digest": "0" * 64,
                })
            per_mission = [len(build_mission(cfg, m).buildings) for m in missions]
            trial = 0
            m_i, within = 0, 0
            while trial < n_enc:
                if within >= per_mission[m_i % len(missions)]:
                    m_i, within = m_i + 1, 0
                mission_pos = m_i % len(missions)
                eid = e0 + n * n_enc + trial
                threat = rng.choices(threats, weights=[cfg.prior[t] for t in threats])[0]
                danger = threat != "none"
                rec = ("gear" if danger else "no_gear") if rng.random() < 0.8 else ("no_gear" if danger else "gear")
                choice = rec if rng.random() < 0.75 else ("no_gear" if rec == "gear" else "gear")
                rt = round(rng.uniform(800, 6000), 1)
                at += timedelta(seconds=rt / 1000 + 2)
                rows[Encounter].append({
                    "id": eid, "session_id": sid, "mission_run_id": mr0 + n * len(missions) + mission_pos,
                    "trial_index": trial, "mission_index": mission_pos, "within_index": within,
                    "practice": has_practice and mission_pos == 0, "building_index": within,
                    "building_id": f"b{within}", "building_name": f"Building {within}", "route_reason": "planned",
                    "travel_minutes": 1.0, "readings": {s_id: cfg.sensors[s_id].readings[0] for s_id in cfg.sensors},
                    "belief": {t: 1 / len(threats) for t in threats}, "values": {"gear": -3.0, "no_gear": -2.5},
                    "components": {}, "model": {}, "recommendation": rec, "tie": False,
                    "shown_ids": ["decision"], "shown_texts": ["I think it is safe."], "shown_text": "I think it is safe.",
                    "word_count": 5, "on_demand": {}, "state_digest": "0" * 64, "assessment_digest": "1" * 64,
                    "presented_at": at, "choice": choice, "chosen_at": at, "client": {},
                    "client_rendered_at": 100.0, "client_chosen_at": 100.0 + rt, "response_ms": rt,
                    "server_response_ms": rt + 20, "viewport": {"width": 1400, "height": 800}, "questions": [],
                    "threat": threat, "hostage": False, "injured": danger and choice == "no_gear",
                    "minutes": (3.0 if choice == "gear" else 0.0) + (4.0 if danger and choice == "no_gear" else 0.0),
                    "health_lost": 2.0 if danger and choice == "no_gear" else 0.0, "reward": {}, "reward_total": -1.0,
                    "robot_correct": (rec == "gear") == danger, "followed": choice == rec,
                    "participant_correct": (choice == "gear") == danger, "after_ids": [], "after_texts": [],
                    "state_digest_after": "0" * 64, "outcome_digest": "2" * 64, "outcome_viewed_ms": 1500.0,
                    "outcome_done_at": at,
                })
                for kind_ in ("encounter", "outcome"):
                    rows[Step].append({"session_id": sid, "seq": seq, "kind": kind_, "payload_hash": "0" * 64, "payload": {}, "response": {"result": None}, "created_at": at})
                    seq += 1
                if trial % 10 == 0:
                    rows[Question].append({"session_id": sid, "encounter_id": eid, "template_id": "S", "answer": "I am 60% confident.", "client_time": 120.0, "asked_at": at})
                    rows[LearningUpdate].append({"session_id": sid, "encounter_id": eid, "data": {"kind": "counts", "sensor": "camera"}})
                trial += 1
                within += 1
            if cfg.quiz is not None:
                rows[Step].append({"session_id": sid, "seq": seq, "kind": "quiz", "payload_hash": "0" * 64, "payload": {}, "response": {"result": {"passed": n % 7 != 3}}, "created_at": at})
                seq += 1
            for r_i in range(len(real)):
                for survey_id in cfg.placements.post_mission:
                    survey = cfg.survey(survey_id)
                    for pos, item in enumerate(survey.items):
                        value: Any
                        if item.type == "likert":
                            value = rng.randint(1, item.points or 2)
                        elif item.type in ("tlx",):
                            value = 5 * rng.randint(0, 20)
                        elif item.type == "text":
                            value = f"my id is {pidtext}"
                        else:
                            value = rng.randint(0, 100)
                        check = None if item.attention is None else value in item.attention.expect
                        rows[SurveyResponse].append({
                            "session_id": sid, "seq": seq, "survey_id": survey_id, "placement": "post_mission",
                            "mission_index": real[r_i], "item_id": item.id, "item_type": item.type,
                            "shown_position": pos, "value": value, "reverse": item.reverse,
                            "subscale": item.subscale, "check_passed": check, "created_at": at,
                        })
                    seq += 1
            rows[Event].append({"session_id": sid, "type": "page", "client_at": 10.0, "step_seq": 1, "data": {"url": f"/s/{cfg.slug}?PROLIFIC_PID={pidtext}"}, "received_at": start})
            rows[Event].append({"session_id": sid, "type": "blur", "client_at": 50.0, "step_seq": 3, "data": {}, "received_at": start})
            if len(rows[Encounter]) >= 5000:
                _flush(s, rows)
        _flush(s, rows)
    return out


def _flush(s: Any, rows: dict[Any, list[dict[str, Any]]]) -> None:
    for model, batch in rows.items():
        if batch:
            s.execute(insert(model), batch)
            batch.clear()
