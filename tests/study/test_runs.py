"""``study.runs.probe_triggers``: when a trust probe follows a building."""

from __future__ import annotations

import yaml
from tests.support.databases import DEMO

from trustscout.study.config.loader import parse_text
from trustscout.study.config.schema import StudyConfig
from trustscout.study.flow import Plan
from trustscout.study.runs import probe_triggers


def _demo(after: list[str], every: int | None = None) -> tuple[StudyConfig, Plan]:
    data = yaml.safe_load(DEMO.read_text("utf-8"))
    data["flow"]["probes"] = {"survey": "probe", "every": every, "after": after}
    cfg = parse_text(yaml.safe_dump(data), "<test>")
    return cfg, Plan.of(cfg)


def test_a_learning_probe_follows_a_shown_learning_explanation_not_every_update() -> None:
    cfg, plan = _demo(["learning"])
    # A learning robot learns at every building; only a shown 'learned' text is the event.
    assert probe_triggers(cfg, plan, 1, 0, True, []) == []
    assert probe_triggers(cfg, plan, 1, 0, True, ["learned"]) == ["learning"]
    assert probe_triggers(cfg, plan, 1, 0, False, ["acknowledgement", "promise"]) == []


def test_probes_every_k_and_after_errors_and_never_in_practice_by_default() -> None:
    cfg, plan = _demo(["robot_error", "learning"], every=3)
    assert probe_triggers(cfg, plan, 1, 2, False, ["learned"]) == [
        "every_k", "robot_error", "learning"]
    assert probe_triggers(cfg, plan, 1, 1, True, []) == []
    assert probe_triggers(cfg, plan, 0, 2, False, ["learned"]) == []
