"""The config reference (docs/config-reference.md) and the editor schema
(docs/study-config.schema.json, `trustscout study schema`) describe every field, stay in
step with the models, and accept exactly what the loader accepts."""

from __future__ import annotations

import json
import re
import typing
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema_rs
import pytest
import yaml
from pydantic import BaseModel

from trustscout.cli import main
from trustscout.study.config import ConfigError, StudyConfig, parse_text
from trustscout.study.config import reference as ref

ROOT = Path(__file__).resolve().parents[3]
REFERENCE = ROOT / "docs" / "config-reference.md"
SCHEMA = ROOT / "docs" / "study-config.schema.json"
CONFIGS = sorted((ROOT / "experiment_configs").glob("*.yaml"))
STALE = "is stale: run `make docs` (or `trustscout study reference > docs/config-reference.md`)"


def _models(model: type[BaseModel], seen: dict[type[BaseModel], None]) -> dict[type[BaseModel], None]:
    if model in seen:
        return seen
    seen[model] = None

    def find(t: Any) -> None:
        if isinstance(t, type) and issubclass(t, BaseModel):
            _models(t, seen)
        for arg in typing.get_args(t):
            find(arg)

    for field in model.model_fields.values():
        find(field.annotation)
    return seen


MODELS = list(_models(StudyConfig, {}))


def _shipped_schema() -> dict[str, Any]:
    return json.loads(SCHEMA.read_text(encoding="utf-8"))  # type: ignore[no-any-return]


def _as_json(text: str) -> Any:
    """A YAML config as an editor's YAML language server hands it to the schema: JSON
    values, mapping keys as text."""
    return json.loads(json.dumps(yaml.safe_load(text)))


def _errors(data: Any) -> list[str]:
    validator = jsonschema_rs.validator_for(_shipped_schema())
    return [f"{'.'.join(map(str, e.instance_path))}: {e.message}" for e in validator.iter_errors(data)]


# --- generated files are current -----------------------------------------------------------


def test_the_reference_page_is_the_one_the_models_generate() -> None:
    assert REFERENCE.exists(), f"{REFERENCE} is missing: run `make docs`"
    assert REFERENCE.read_text(encoding="utf-8") == ref.render(), f"docs/config-reference.md {STALE}"


def test_the_shipped_schema_is_the_one_the_models_generate() -> None:
    assert SCHEMA.exists(), f"{SCHEMA} is missing: run `make docs`"
    assert SCHEMA.read_text(encoding="utf-8") == ref.schema_text(), (
        "docs/study-config.schema.json is stale: run `make docs`"
    )


def test_the_cli_prints_the_shipped_schema_and_reference(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["study", "schema"]) == 0
    printed = capsys.readouterr().out
    schema = json.loads(printed)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert jsonschema_rs.meta.is_valid(schema)
    assert printed == SCHEMA.read_text(encoding="utf-8")
    assert main(["study", "reference"]) == 0
    assert capsys.readouterr().out == REFERENCE.read_text(encoding="utf-8")


# --- every field is described ---------------------------------------------------------------


def test_every_field_of_every_model_has_a_description() -> None:
    missing = [
        f"{m.__name__}.{name}"
        for m in MODELS
        for name, field in m.model_fields.items()
        if len((field.description or "").split()) < 4
    ]
    assert len(MODELS) > 30 and not missing, f"fields without a real description: {missing}"


def test_the_reference_gives_every_field_its_type_default_and_description() -> None:
    text = REFERENCE.read_text(encoding="utf-8")
    entries = ref.entries()
    by_name: dict[str, list[ref.Entry]] = {}
    for e in entries:
        by_name.setdefault(re.split(r"\.|\[\]", e.path)[-1] or e.path, []).append(e)
    problems = []
    for m in MODELS:
        for name, field in m.model_fields.items():
            desc = " ".join((field.description or "").split())
            listed = [e for e in by_name.get(name, []) if e.description == desc]
            if not listed:
                problems.append(f"{m.__name__}.{name}: not in the reference")
                continue
            for e in listed:
                if not e.type:
                    problems.append(f"{e.path}: no type")
                if e.required != field.is_required():
                    problems.append(f"{e.path}: required is {e.required}")
                if not field.is_required() and not e.default:
                    problems.append(f"{e.path}: no default")
                block = f"`{e.path}`\n\nType: {e.type} · "
                if block not in text or desc not in text:
                    problems.append(f"{e.path}: not on the page")
    assert not problems, "\n".join(problems)


def test_the_reference_shows_defaults_bounds_and_choices_a_researcher_looks_up() -> None:
    text = REFERENCE.read_text(encoding="utf-8")
    assert ("### `flow.idle_timeout_minutes`\n\nType: number · Default: `30` · Allowed: more than 0\n"
            in text)
    assert ("### `route.mode`\n\nType: text · Default: `scripted` · "
            "Allowed: one of `scripted`, `lookahead`, `directed`\n") in text
    assert "### `missions[].buildings[].threat`\n\nType: text · **Required**" in text
    assert "## `prior`\n\nType: mapping of id to number · **Required** · Allowed: keys: an id" in text
    assert "each value: from 0 to 1" in text.split("## `prior`")[1].split("##")[0]
    assert "### `sensors.<sensor>.table`" in text


# --- the schema accepts what the loader accepts ---------------------------------------------


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_every_shipped_config_validates_against_the_shipped_schema(path: Path) -> None:
    assert _errors(_as_json(path.read_text(encoding="utf-8"))) == []


def test_the_schema_accepts_bare_yaml_booleans_where_the_loader_does() -> None:
    """Unquoted `true`/`false` readings and `yes`/`no` levels load (the loader turns them
    into text); the editor must not mark them as mistakes."""
    text = (ROOT / "experiment_configs" / "wang2016.yaml").read_text(encoding="utf-8")
    bare = text.replace('"true"', "true").replace('"false"', "false")
    bare = bare.replace('acknowledgement: ["yes", "no"]', "acknowledgement: [yes, no]")
    assert bare != text and "[yes, no]" in bare and "readings: [true, false]" in bare
    parse_text(bare, "bare.yaml")  # the loader accepts it …
    assert _errors(_as_json(bare)) == []  # … and so does the schema


@pytest.mark.parametrize(
    ("change", "where"),
    [
        (("rewards", "gear_minuets", 3), "rewards"),
        (("prior", "none", 1.5), "prior.none"),
        (("route", "mode", "fastest"), "route.mode"),
        ((None, "language", "xx"), "language"),
        (("recruitment", "completed", {"redirect_url": "prolific.com"}), "recruitment.completed.redirect_url"),
    ],
)
def test_the_schema_rejects_what_the_loader_rejects(change: tuple[Any, str, Any], where: str) -> None:
    data = _as_json((ROOT / "experiment_configs" / "demo.yaml").read_text(encoding="utf-8"))
    section, key, value = change
    (data if section is None else data.setdefault(section, {}))[key] = value
    with pytest.raises(ConfigError):
        parse_text(json.dumps(data), "changed.yaml")
    errors = _errors(data)
    assert errors and any(e.startswith(where) or e.startswith(where.rsplit(".", 1)[0]) for e in errors), errors


# --- the reference lists every field the shipped configs use --------------------------------


def _resolve(node: dict[str, Any], defs: dict[str, Any], data: Any) -> dict[str, Any]:
    """The schema node that describes ``data``: through ``$ref`` and the matching ``anyOf``."""
    while True:
        if "$ref" in node:
            node = defs[node["$ref"].rsplit("/", 1)[-1]]
        elif "anyOf" in node:
            want = "object" if isinstance(data, dict) else "array" if isinstance(data, list) else None
            fits = [m for m in node["anyOf"] if want and (m.get("type") == want or "$ref" in m)]
            if not fits:
                return {}
            node = fits[0]
        else:
            return node


def _used_paths(data: Any, node: dict[str, Any], defs: dict[str, Any], path: str) -> Iterator[str]:
    """Every field path a config sets, mapping keys as written (``sensors.camera.label``)."""
    node = _resolve(node, defs, data)
    if isinstance(data, dict) and "properties" in node:
        for key, value in data.items():
            sub = f"{path}.{key}" if path else key
            yield sub
            yield from _used_paths(value, node["properties"][key], defs, sub)
    elif isinstance(data, dict):
        inner = node.get("additionalProperties") or next(iter(node.get("patternProperties", {}).values()), None)
        if isinstance(inner, dict):
            for key, value in data.items():
                yield from _used_paths(value, inner, defs, f"{path}.{key}")
    elif isinstance(data, list) and isinstance(node.get("items"), dict):
        for item in data:
            yield from _used_paths(item, node["items"], defs, path + "[]")


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_the_reference_lists_every_field_the_shipped_configs_use(path: Path) -> None:
    text = REFERENCE.read_text(encoding="utf-8")
    headings = re.findall(r"^#{2,3} `([^`]+)`$", text, flags=re.M)
    # `<sensor>` in a heading stands for any key the config chooses.
    patterns = [re.compile("^" + re.sub(r"<[^>]+>", "[^.]+", re.escape(h)) + "$") for h in headings]
    schema = _shipped_schema()
    used = sorted(set(_used_paths(_as_json(path.read_text(encoding="utf-8")), schema, schema["$defs"], "")))
    assert len(used) > 40
    unlisted = [u for u in used if not any(p.match(u) for p in patterns)]
    assert not unlisted, f"{path.name} uses fields the reference does not list: {unlisted}"


def test_the_readme_points_researchers_to_the_reference_and_the_schema() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Configuring conditions", 1)[1].split("\n## ", 1)[0]
    assert "[docs/config-reference.md](docs/config-reference.md)" in section
    assert "trustscout study schema" in section
    modeline = re.search(r"# yaml-language-server: \$schema=(\S+)", section)
    assert modeline, "the README shows the line that turns on editor completion"
    # The line as written works in a file of experiment_configs/.
    assert (ROOT / "experiment_configs" / modeline.group(1)).resolve() == SCHEMA.resolve()
