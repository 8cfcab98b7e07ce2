"""The oTree project that ``bench.versus_otree`` generates (``bench/otree_app.py``), read without oTree.

oTree itself is not installed in TrustScout's venv (the benchmark puts it in its own), so
these tests read the files as oTree would find them: Python that parses, the names oTree 6
looks up in ``settings.py`` and in a single-file app, and templates whose blocks close.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from bench.otree_app import APP, CONFIG, OTREE_VERSION, ROUNDS, project_files, write_project


def _assigned(tree: ast.Module) -> dict[str, ast.expr]:
    return {t.id: node.value for node in tree.body if isinstance(node, ast.Assign)
            for t in node.targets if isinstance(t, ast.Name)}


def test_settings_name_a_session_config_of_the_app() -> None:
    tree = ast.parse(project_files()["settings.py"])
    names = _assigned(tree)
    for required in ("SESSION_CONFIGS", "SESSION_CONFIG_DEFAULTS", "PARTICIPANT_FIELDS", "SESSION_FIELDS",
                     "LANGUAGE_CODE", "REAL_WORLD_CURRENCY_CODE", "USE_POINTS", "ADMIN_USERNAME",
                     "ADMIN_PASSWORD", "SECRET_KEY"):
        assert required in names, required
    configs = names["SESSION_CONFIGS"]
    assert isinstance(configs, ast.List) and len(configs.elts) == 1
    (config,) = configs.elts
    assert isinstance(config, ast.Call) and ast.unparse(config.func) == "dict"
    kwargs = {k.arg: ast.literal_eval(k.value) for k in config.keywords}
    assert kwargs["name"] == CONFIG
    assert kwargs["app_sequence"] == [APP]
    assert kwargs["num_demo_participants"] == 1


def test_the_app_has_one_player_ten_rounds_and_a_choice_then_a_results_page() -> None:
    files = project_files()
    tree = ast.parse(files[f"{APP}/__init__.py"])
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    for model, base in (("C", "BaseConstants"), ("Subsession", "BaseSubsession"), ("Group", "BaseGroup"),
                        ("Player", "BasePlayer"), ("Choice", "Page"), ("Results", "Page")):
        assert [b.id for b in classes[model].bases] == [base]  # type: ignore[attr-defined]
    constants = _assigned(ast.Module(body=classes["C"].body, type_ignores=[]))
    assert ast.literal_eval(constants["NAME_IN_URL"]) == APP
    assert ast.literal_eval(constants["PLAYERS_PER_GROUP"]) is None
    assert ast.literal_eval(constants["NUM_ROUNDS"]) == ROUNDS == 10
    choice = _assigned(ast.Module(body=classes["Choice"].body, type_ignores=[]))
    assert ast.literal_eval(choice["form_model"]) == "player"
    assert ast.literal_eval(choice["form_fields"]) == ["choice"]
    player = _assigned(ast.Module(body=classes["Player"].body, type_ignores=[]))
    assert "choice" in player
    assert [n.id for n in _assigned(tree)["page_sequence"].elts] == ["Choice", "Results"]  # type: ignore[attr-defined]
    assert files["requirements.txt"] == f"otree=={OTREE_VERSION}\n"


def test_every_template_closes_its_blocks_and_ifs_and_the_choice_page_has_its_form() -> None:
    files = project_files()
    for name in ("Choice", "Results"):
        html = files[f"{APP}/{name}.html"]
        tags = re.findall(r"\{\{\s*(\w+)", html)
        assert tags.count("block") == tags.count("endblock") == 2, name
        assert tags.count("if") == tags.count("endif"), name
        assert "next_button" in tags, name
    assert "formfields" in re.findall(r"\{\{\s*(\w+)", files[f"{APP}/Choice.html"])


def test_writing_the_project_twice_leaves_the_same_files(tmp_path: Path) -> None:
    write_project(tmp_path)
    (tmp_path / "settings.py").write_text("broken")
    write_project(tmp_path)
    got = {str(p.relative_to(tmp_path)): p.read_text() for p in tmp_path.rglob("*") if p.is_file()}
    assert got == project_files()
