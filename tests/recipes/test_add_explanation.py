"""Recipe "Add an explanation type" (ARCHITECTURE.md): template + context + config switch.

Followed once on the live registries: a template ``threat_odds`` in the shipped templates,
a context key ``threat_in_ten`` computed from the robot's belief, and the id listed in the
transparent condition's ``shows``.  A participant of that condition then reads it after
the robot's other texts at every real building, with the number the belief gives, and the
archive records it among the texts shown.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from tests.recipes.support import archive_table, demo, encounters, play, served
from trustscout.domain import robot as robot_module
from trustscout.domain.explanation import context as context_module
from trustscout.domain.explanation.templates import POMDP_TEMPLATES
from trustscout.domain.rounding import whole

TEMPLATE = "Out of 10 buildings that read like the {{ building }}, about {{ threat_in_ten }} hide a threat."


def _with_threat_in_ten(**kwargs: Any) -> dict[str, Any]:
    """What the recipe adds to ``assessment_context``: one key, from the model's own belief."""
    out = context_module.assessment_context(**kwargs)
    out["threat_in_ten"] = whole(10 * (1.0 - kwargs["belief"]["none"]))
    return out


@pytest.fixture()
def threat_odds(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(POMDP_TEMPLATES, "threat_odds", TEMPLATE)                 # 1. template
    monkeypatch.setattr(robot_module, "assessment_context", _with_threat_in_ten)  # 2. context


def test_a_new_explanation_is_shown_where_the_config_lists_it(tmp_path: Path, threat_odds: None) -> None:
    cfg = demo("explanationrecipe")
    cfg["explanation_sets"]["transparent"]["shows"] = ["Omega", "S", "threat_odds"]  # 3. switch
    with served(tmp_path, cfg) as (client, url):
        history = play(client, "explanationrecipe")
        rows = archive_table(url, "explanationrecipe", "encounters", tmp_path)

    real = [e for e in encounters(history) if not e["mission"].get("practice")]
    assert real
    for step in real:
        assert [r["id"] for r in step["report"]] == ["decision", "Omega", "S", "threat_odds"]
    exported = [r for r in rows if r["practice"] == "false"]
    assert len(exported) == len(real)
    for r in exported:
        assert r["shown_ids"] == "decision|Omega|S|threat_odds"
        p_threat = 1.0 - float(r["belief_none"])
        in_ten = math.floor(10 * p_threat + 0.5)  # round half up, as every shown number
        assert r["shown_text"].endswith(
            f"Out of 10 buildings that read like the {r['building_name']}, about {in_ten} hide a threat.")


def test_a_misspelt_context_key_in_the_new_template_is_refused_at_load(tmp_path: Path,
                                                                      threat_odds: None,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Config load renders every shown text for every condition, so a template that names a
    key the context does not have never reaches a participant."""
    from trustscout.study.config import ConfigError, parse_text

    monkeypatch.setitem(POMDP_TEMPLATES, "threat_odds", TEMPLATE.replace("threat_in_ten", "threat_in_10"))
    cfg = demo("explanationtypo")
    cfg["explanation_sets"]["transparent"]["shows"] = ["Omega", "S", "threat_odds"]
    import yaml

    with pytest.raises(ConfigError) as err:
        parse_text(yaml.safe_dump(cfg, sort_keys=False), "<recipe>")
    assert "threat_odds" in str(err.value.issues)
