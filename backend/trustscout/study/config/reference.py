"""The study config's JSON Schema, and the reference page generated from it.

``config_schema()`` is what ``trustscout study schema`` prints (and
``docs/study-config.schema.json`` holds) for editor completion; ``render()`` is
``docs/config-reference.md``.  Both come from the pydantic models alone (each field's
``Field(description=...)``), so the page, the schema and the code cannot drift apart
(``make docs`` rewrites both files; a test fails when they are stale).

The page lists every field by its path: ``a.b`` is field ``b`` inside ``a``, ``a[]`` an
item of the list ``a``, ``a.<name>`` an entry of a mapping whose keys the researcher
chooses.  Models used in several places are listed at each place, so every path a config
can use appears literally.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from pydantic.json_schema import GenerateJsonSchema, JsonSchemaValue
from pydantic_core import core_schema

from trustscout.study.config.schema import StudyConfig

DIALECT = "https://json-schema.org/draft/2020-12/schema"
SCHEMA_TITLE = "TrustScout study config"
SLUG_PATTERN = "^[a-z0-9][a-z0-9_]*$"

#: Placeholder for the keys of a mapping the researcher names, by the mapping's path.
KEY_NAMES: dict[str, str] = {
    "sensors": "<sensor>",
    "abilities": "<ability>",
    "explanation_sets": "<set>",
    "learning": "<level>",
}

Json = dict[str, Any]


class _FactoryDefaults(GenerateJsonSchema):
    """Pydantic leaves ``default_factory`` defaults out of the schema; editors and the
    reference need them (``route`` defaults to ``{mode: scripted, …}``)."""

    def get_default_value(self, schema: core_schema.WithDefaultSchema) -> Any:
        factory = schema.get("default_factory")
        if factory is not None and not schema.get("default_factory_takes_data"):
            return factory()  # type: ignore[call-arg]
        return super().get_default_value(schema)

    def generate(self, schema: core_schema.CoreSchema, mode: Any = "validation") -> JsonSchemaValue:
        return _tidy(super().generate(schema, mode=mode))


def _tidy(node: Any) -> Any:
    """Descriptions on one line each (class docstrings wrap at the source's width), in
    Markdown (reStructuredText ````x```` becomes ```x```), as editors show them."""
    if isinstance(node, dict):
        return {
            k: " ".join(v.replace("``", "`").split()) if k == "description" and isinstance(v, str) else _tidy(v)
            for k, v in node.items()
        }
    if isinstance(node, list):
        return [_tidy(v) for v in node]
    return node


def config_schema() -> Json:
    """The JSON Schema (draft 2020-12) of a study config file."""
    body = StudyConfig.model_json_schema(schema_generator=_FactoryDefaults)
    body.pop("title", None)
    return {"$schema": DIALECT, "title": SCHEMA_TITLE, **body}


def schema_text() -> str:
    return json.dumps(config_schema(), indent=2, ensure_ascii=False) + "\n"


@dataclass(frozen=True)
class Entry:
    """One field of the reference: what a researcher looks up."""

    path: str
    type: str
    required: bool
    default: str | None
    allowed: tuple[str, ...]
    description: str

    @property
    def depth(self) -> int:
        return self.path.count(".") + self.path.count("[]")


def entries(schema: Json | None = None) -> list[Entry]:
    """Every field a config can set, in the order of the models, parents before children."""
    schema = schema or config_schema()
    out: list[Entry] = []
    _walk(schema, "", schema["$defs"], out)
    return out


def _walk(obj: Mapping[str, Any], prefix: str, defs: Mapping[str, Any], out: list[Entry]) -> None:
    required = set(obj.get("required", ()))
    for name, prop in obj["properties"].items():
        path = prefix + name
        children = list(_children(path, prop, defs))
        out.append(Entry(
            path=path,
            type=_type(prop, defs),
            required=name in required,
            default=None if name in required else _default(prop, bool(children), defs),
            allowed=tuple(dict.fromkeys(_allowed(prop))),
            description=" ".join(str(prop.get("description", "")).split()),
        ))
        for child_prefix, model in children:
            _walk(model, child_prefix, defs, out)


def _ref(node: Mapping[str, Any], defs: Mapping[str, Any]) -> Mapping[str, Any] | None:
    ref = node.get("$ref")
    return defs[ref.rsplit("/", 1)[-1]] if isinstance(ref, str) else None


def _members(node: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    """The non-null alternatives of a node (itself when it has none).  A text that may
    also be written as a bare YAML boolean (a reading ``true``, a level ``yes``) is a text:
    the loader turns the boolean into its text."""
    if "anyOf" not in node:
        return [node]
    members = [m for m in node["anyOf"] if m.get("type") != "null"]
    kinds = [m.get("type") for m in members]
    if sorted(map(str, kinds)) == ["boolean", "string"]:
        return [m for m in members if m.get("type") == "string"]
    return members


def _mapping_value(node: Mapping[str, Any]) -> Mapping[str, Any] | None:
    if isinstance(node.get("additionalProperties"), dict):
        return node["additionalProperties"]  # type: ignore[no-any-return]
    patterns = node.get("patternProperties")
    if patterns:
        return next(iter(patterns.values()))  # type: ignore[no-any-return]
    return None


def _children(path: str, node: Mapping[str, Any], defs: Mapping[str, Any]) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """``(prefix, model schema)`` of the fields listed under the field at ``path``."""
    for member in _members(node):
        model = _ref(member, defs)
        if model is not None:
            yield path + ".", model
        elif member.get("type") == "array" and isinstance(member.get("items"), dict):
            yield from _children(path + "[]", member["items"], defs)
        elif member.get("type") == "object" and (value := _mapping_value(member)) is not None:
            key = KEY_NAMES.get(re.sub(r"\[\]", "", path), "<name>")
            yield from _children(f"{path}.{key}", value, defs)


_SCALARS = {"string": "text", "integer": "whole number", "number": "number", "boolean": "true or false"}


def _plural(kind: str) -> str:
    if kind.startswith(("list", "mapping", "pair", "`")):
        return kind
    if kind == "true or false":
        return "true/false values"
    return kind + "s" if kind.endswith(("object", "number", "text")) else kind


def _kinds(node: Mapping[str, Any], defs: Mapping[str, Any]) -> list[str]:
    kinds = list(dict.fromkeys(_one_type(m, defs) for m in _members(node)))
    if "whole number" in kinds and "number" in kinds:
        kinds.remove("whole number")
    return kinds


def _type(node: Mapping[str, Any], defs: Mapping[str, Any]) -> str:
    return " or ".join(_kinds(node, defs))


def _one_type(node: Mapping[str, Any], defs: Mapping[str, Any]) -> str:
    if "$ref" in node:
        return "object"
    if "const" in node:
        return f"`{node['const']}`"
    if "anyOf" in node:
        return _type(node, defs)
    kind = node.get("type")
    if kind == "array":
        prefix = node.get("prefixItems")
        if prefix:
            inner = [_one_type(p, defs) for p in prefix]
            return f"pair of {inner[0]}s" if len(inner) == 2 and inner[0] == inner[1] else f"list of {', '.join(inner)}"
        items = node.get("items")
        if not isinstance(items, dict):
            return "list"
        return "list of " + " or ".join(_plural(k) for k in _kinds(items, defs))
    if kind == "object":
        value = _mapping_value(node)
        if value is None:
            return "mapping"
        key = "id" if node.get("patternProperties") else "text"
        inner = _type(value, defs)
        return f"mapping of {key} to {'(' + inner + ')' if inner.startswith('mapping') else inner}"
    if isinstance(kind, str):
        return _SCALARS.get(kind, kind)
    return "any value"


def _plain(value: Any) -> Any:
    """Whole floats as integers (``1`` rather than ``1.0``), inside lists and mappings too."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _number(value: Any) -> str:
    return f"{value:,}" if isinstance(value, int) and abs(value) >= 10_000 else f"{value:g}"


def _pattern_words(pattern: str) -> str:
    if pattern == SLUG_PATTERN:
        return "an id (lower-case letters a–z, digits and `_`, not starting with `_`)"
    if pattern == "^https?://":
        return "starts with `http://` or `https://`"
    return f"matches the pattern `{pattern}`"


def _scalar_rules(node: Mapping[str, Any]) -> list[str]:
    out: list[str] = []
    if "enum" in node:
        out.append("one of " + ", ".join(f"`{v}`" for v in node["enum"]))
    lo = next(((k, node[k]) for k in ("minimum", "exclusiveMinimum") if k in node), None)
    hi = next(((k, node[k]) for k in ("maximum", "exclusiveMaximum") if k in node), None)
    low = lo and ("at least " if lo[0] == "minimum" else "more than ") + _number(lo[1])
    high = hi and ("at most " if hi[0] == "maximum" else "less than ") + _number(hi[1])
    if lo and hi and lo[0] == "minimum" and hi[0] == "maximum":
        out.append(f"from {_number(lo[1])} to {_number(hi[1])}")
    elif low or high:
        out.append(" and ".join(str(x) for x in (low, high) if x))
    if "pattern" in node:
        out.append(_pattern_words(node["pattern"]))
    if "minLength" in node:
        out.append(f"at least {node['minLength']} characters")
    if "maxLength" in node:
        out.append(f"at most {node['maxLength']} characters")
    if node.get("pattern") == SLUG_PATTERN and node.get("maxLength") == 64:
        out = [r for r in out if not r.startswith(("an id", "at most 64"))]
        out.append(_pattern_words(SLUG_PATTERN)[:-1] + ", at most 64 characters)")
    if node.get("type") == "array" and "prefixItems" not in node:
        if "minItems" in node:
            out.append(f"at least {node['minItems']} item" + ("s" if node["minItems"] > 1 else ""))
        if "maxItems" in node:
            out.append(f"at most {node['maxItems']} items")
    if node.get("type") == "object" and "minProperties" in node:
        out.append(f"at least {node['minProperties']} entr" + ("ies" if node["minProperties"] > 1 else "y"))
    return out


def _allowed(node: Mapping[str, Any], scope: str = "") -> Iterator[str]:
    """Plain-words rules on a field's values (bounds, choices, patterns), nested ones
    prefixed by where they apply, innermost ("each item:", "keys:", "each value:"); the
    type says how they nest."""
    def scoped(rules: list[str], where: str) -> Iterator[str]:
        if rules:
            yield (f"{where}: " if where else "") + ", ".join(rules)

    for member in _members(node):
        if "$ref" in member:
            continue
        if "const" in member and len(_members(node)) > 1:
            continue  # named by the type already ("`crossed` or list of objects")
        yield from scoped(_scalar_rules(member), scope)
        if member.get("type") == "array" and isinstance(member.get("items"), dict):
            yield from _allowed(member["items"], "each item")
        if member.get("type") == "object":
            for pattern in member.get("patternProperties", {}):
                key = {**member.get("propertyNames", {}), "pattern": pattern, "type": "string"}
                yield from scoped(_scalar_rules(key), "keys")
            value = _mapping_value(member)
            if value is not None:
                yield from _allowed(value, "each value")


def _default(node: Mapping[str, Any], has_children: bool, defs: Mapping[str, Any]) -> str | None:
    if "default" not in node:
        return None
    value = node["default"]
    if value is None:
        return "not set"
    if has_children and isinstance(value, dict) and any(_ref(m, defs) for m in _members(node)):
        return "each field's own default (below)"
    if isinstance(value, str):
        if value == "":
            return '`""` (empty)'
        return f"`{value}`" if re.fullmatch(r"[\w.-]{1,40}", value) else f"“{value}”"
    return "`" + json.dumps(_plain(value), ensure_ascii=False) + "`"


def _anchor(path: str) -> str:
    """GitHub's heading anchor for ``### `path` ``."""
    return re.sub(r"[^a-z0-9_\- ]", "", path.lower()).replace(" ", "-")


def _block(e: Entry) -> list[str]:
    heading = "##" if e.depth == 0 else "###"
    facts = [f"Type: {e.type}"]
    facts.append("**Required**" if e.required else f"Default: {e.default or 'not set'}")
    if e.allowed:
        facts.append("Allowed: " + "; ".join(e.allowed))
    return [f"{heading} `{e.path}`", "", " · ".join(facts), "", e.description, ""]


INTRO = """\
# Study config reference

<!-- Generated from the config models by `trustscout study reference` (`make docs`).
     Do not edit by hand: change the field's description in backend/trustscout/study/config/. -->

A study is one YAML file (start from `experiment_configs/demo.yaml`). This page lists every
field such a file can set, with its type, its default, the values it allows and what it
does. Check a file with `trustscout study validate FILE`: it lists every problem with its
line.

How to read a field's path:

- `flow.idle_timeout_minutes` is the field `idle_timeout_minutes` inside `flow:`.
- `[]` stands for each item of a list: `missions[].name` is the `name` of every mission.
- `<sensor>` (or `<ability>`, `<set>`, `<level>`, `<name>`) stands for a key you choose:
  `sensors.<sensor>.label` is the `label` in `sensors: {camera: {label: camera}}`.
- **Required** fields must be given whenever the section around them is given; every other
  field may be left out and then takes its default. "Not set" means the feature is off or
  another field's value is used, as the description says.
- Types: *text*, *whole number*, *number*, *true or false*, *list*, *mapping* (keys you
  choose, each with a value) and *object* (the fixed fields listed after it).

**Editor completion.** `trustscout study schema` prints the same rules as a JSON Schema
(also shipped as [`docs/study-config.schema.json`](study-config.schema.json)). With the
YAML extension (Red Hat) in VS Code, make this the first line of a study file (the path is
relative to the file), and the editor completes field names, shows these descriptions and
marks mistakes as you type:

```yaml
# yaml-language-server: $schema=../docs/study-config.schema.json
```
"""


def render(schema: Json | None = None) -> str:
    """The whole ``docs/config-reference.md``."""
    all_entries = entries(schema)
    top = [e for e in all_entries if e.depth == 0]
    lines = [INTRO, "## Contents", ""]
    lines += [f"- [`{e.path}`](#{_anchor(e.path)})" for e in top]
    lines.append("")
    for e in all_entries:
        lines += _block(e)
    return "\n".join(lines).rstrip("\n") + "\n"
