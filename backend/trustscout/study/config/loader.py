"""Read a study YAML into a ``StudyConfig``; every problem names the file, field and line.

PyYAML's composed node tree gives each value its line, keyed by the same path pydantic
reports, so ``missions.2.buildings.4.threat`` can be shown as ``demo.yaml:57``.  Duplicate
keys — silently last-one-wins in plain YAML — are reported as errors too.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from trustscout.study.config.schema import Loc, StudyConfig, references


@dataclass(frozen=True)
class Issue:
    file: str
    loc: Loc
    line: int | None
    message: str

    @property
    def path(self) -> str:
        return ".".join(str(p) for p in self.loc) or "(top level)"

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.path}: {self.message}"


class ConfigError(ValueError):
    def __init__(self, issues: Iterable[Issue]) -> None:
        self.issues = list(issues)
        super().__init__("\n".join(str(i) for i in self.issues))


def _lines(node: yaml.Node, loc: Loc, out: dict[Loc, int], dupes: list[tuple[Loc, int]]) -> None:
    out[loc] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: set[Any] = set()
        for key, value in node.value:
            k = key.value
            if k in seen:
                dupes.append(((*loc, k), key.start_mark.line + 1))
            seen.add(k)
            out[(*loc, k)] = key.start_mark.line + 1
            _lines(value, (*loc, k), out, dupes)
            out[(*loc, k)] = key.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _lines(item, (*loc, i), out, dupes)


def _line_for(lines: dict[Loc, int], loc: Loc) -> int | None:
    for n in range(len(loc), -1, -1):
        key = tuple(str(p) if not isinstance(p, int) else p for p in loc[:n])
        if key in lines:
            return lines[key]
        # YAML keys that look like booleans or numbers are stored by their text.
        alt = tuple(str(p) for p in loc[:n])
        if alt in lines:
            return lines[alt]
    return None


def parse_text(text: str, filename: str = "<config>") -> StudyConfig:
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        raise ConfigError([Issue(filename, (), line, f"not valid YAML: {exc}")]) from exc
    if node is None or not isinstance(data, dict):
        raise ConfigError([Issue(filename, (), 1, "the file must be a mapping of study settings")])
    lines: dict[Loc, int] = {}
    dupes: list[tuple[Loc, int]] = []
    _lines(node, (), lines, dupes)
    issues = [Issue(filename, loc, line, "key appears twice") for loc, line in dupes]
    try:
        cfg = StudyConfig.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors():
            loc = tuple(
                p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-"))
            )
            issues.append(Issue(filename, loc, _line_for(lines, loc), _message(err)))
        raise ConfigError(issues) from None
    issues += [Issue(filename, loc, _line_for(lines, loc), msg) for loc, msg in references(cfg)]
    if not issues:
        from trustscout.study.validation import rendering_issues  # imports the robot factory

        issues += [Issue(filename, loc, _line_for(lines, loc), msg) for loc, msg in rendering_issues(cfg)]
    if issues:
        raise ConfigError(issues)
    return cfg


def _message(err: Any) -> str:
    msg = str(err["msg"])
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    if err["type"] == "extra_forbidden":
        msg = "unknown field (check its spelling)"
    return msg


def load_file(path: str | Path) -> StudyConfig:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(
            [Issue(str(path), (), None, f"cannot read file: {exc.strerror}")]
        ) from exc
    return parse_text(text, str(path))
