"""The study's own texts for an ethics board, condition-free: recruitment and ending texts,
the eligibility questions, every survey item with its response options, the comprehension
quiz with its answers, and the mission briefings.  ``robot_texts.all_texts`` adds, per
condition, the consent, instructions and debrief and everything the robot says.
"""

from __future__ import annotations

from trustscout.study.config.schema import StudyConfig
from trustscout.study.config.surveys import ItemCfg

ENDINGS = ("eligibility", "completion", "declined", "screened_out", "full", "failed_checks",
           "withdrawn", "expired", "already_participated")


def _item(item: ItemCfg, sensor_labels: dict[str, str]) -> list[str]:
    notes = [n for n, on in (("optional", not item.required), ("reverse-keyed", item.reverse),
                             ("manipulation check", item.manipulation_check)) if on]
    if item.attention is not None:
        expected = ", ".join(str(e) for e in item.attention.expect)
        labels = {str(o.value): o.label for o in item.choice_options()}
        named = ", ".join(labels[str(e)] for e in item.attention.expect if labels.get(str(e)))
        notes.append(f"attention check, passed with {expected}" + (f" ({named})" if named else ""))
    head = f"  - {item.id} ({item.type}{'; ' + '; '.join(notes) if notes else ''}): {item.prompt}"
    return [head] + [f"      {line}" for line in item.answer_lines(sensor_labels)]


def _placement(cfg: StudyConfig, survey_id: str) -> str:
    where = [label for label, ids in (
        ("before the instructions", cfg.placements.pre),
        ("after the practice mission", cfg.placements.after_practice),
        ("after each mission", cfg.placements.post_mission),
        ("at the end", cfg.placements.post),
    ) if survey_id in ids]
    probes = cfg.flow.probes
    if probes is not None and probes.survey == survey_id:
        when = ([f"every {probes.every} buildings"] if probes.every else []) + [
            f"after each {t.replace('_', ' ')}" for t in probes.after]
        where.append("during missions, " + " and ".join(when))
    return "; ".join(where) or "not placed"


def study_texts(cfg: StudyConfig) -> list[str]:
    """Lines: the texts every condition shares."""
    out: list[str] = []
    for name in ENDINGS:
        out += [f"[{name}] {getattr(cfg.texts, name)}"]
    if cfg.texts.contact:
        out += [f"[contact] {cfg.texts.contact}"]
    if cfg.bonus is not None:
        out += [f"[bonus] {cfg.bonus.text}"]
    sensor_labels = {sid: s.label for sid, s in cfg.sensors.items()}
    questions = cfg.eligibility.questions if cfg.eligibility else []
    if questions:
        out += ["", f"Eligibility: {cfg.texts.eligibility_title}", cfg.texts.eligibility]
        for q in questions:
            out += _item(q, sensor_labels)
    for survey in cfg.surveys:
        out += ["", f"Survey {survey.id}: {survey.title} ({_placement(cfg, survey.id)}"
                    f"{'; items in random order' if survey.randomize else ''})"]
        if survey.instructions:
            out.append(survey.instructions)
        for item in survey.items:
            out += _item(item, sensor_labels)
    if cfg.quiz:
        quiz = cfg.quiz
        out += ["", f"Quiz: {cfg.texts.quiz_title} ({quiz.needed()} of {len(quiz.questions)} right to pass, "
                    f"{quiz.attempts} attempt(s); on failing: {quiz.on_fail.replace('_', ' ')})", cfg.texts.quiz]
        for q in quiz.questions:
            correct = next(o.label for o in q.choice_options() if o.value == q.correct)
            out += [f"  - {q.id}: {q.prompt}"] + [f"      {o.label}" for o in q.choice_options()]
            out += [f"      correct answer: {correct}"] + ([f"      feedback: {q.feedback}"] if q.feedback else [])
    out += ["", "Missions"]
    for mission in cfg.all_missions():
        practice = " (practice)" if cfg.practice is not None and mission.id == cfg.practice.id else ""
        out += [f"  - {mission.name}{practice}: {mission.briefing}"]
    return out
