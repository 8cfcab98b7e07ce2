"""Compile and render templates in a sandboxed, strict-undefined Jinja2 environment.

Strict undefined turns a misspelt variable in a researcher's override into an error at
config load instead of a silently empty sentence shown to participants.  Whitespace is
folded after rendering so templates can be written on several lines.  The environment
bounds each render's work and text (``bounds``), so a template cannot hang a server.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from jinja2 import StrictUndefined, Template, TemplateError

from trustscout.domain.explanation.bounds import (
    CURRENT,
    MAX_SOURCE,
    MAX_TEXT,
    BoundedEnvironment,
    BoundExceeded,
    Budget,
)
from trustscout.domain.explanation.data_context import with_article


def _sentence(text: str) -> str:
    """Upper-case the first letter only (``capitalize`` would lower-case "NBC")."""
    return text[:1].upper() + text[1:]


def _environment() -> BoundedEnvironment:
    env = BoundedEnvironment(undefined=StrictUndefined, autoescape=False)
    env.add_filter("sentence", _sentence)
    env.add_filter("article", with_article)  # "a 37%", "an 86%", "a more than 99%"
    return env


_ENV = _environment()


class TemplateProblem(ValueError):
    """A template that does not compile or does not render against its context."""

    def __init__(self, template_id: str, message: str) -> None:
        super().__init__(f"template {template_id!r}: {message}")
        self.template_id = template_id


class Explainer:
    """A compiled set of templates; ``render`` folds whitespace and strips."""

    def __init__(self, sources: Mapping[str, str]) -> None:
        self.sources = dict(sources)
        self._compiled: dict[str, Template] = {}
        for tid, source in self.sources.items():
            if len(source) > MAX_SOURCE:
                raise TemplateProblem(tid, f"the template is {len(source):,} characters long; at most {MAX_SOURCE:,}")
            try:
                self._compiled[tid] = _ENV.from_string(source)
            except TemplateError as exc:
                raise TemplateProblem(tid, str(exc)) from exc
            except (RecursionError, MemoryError) as exc:
                raise TemplateProblem(tid, "the template is nested too deeply to compile") from exc

    def ids(self) -> tuple[str, ...]:
        return tuple(self._compiled)

    def render(self, template_id: str, context: Mapping[str, Any]) -> str:
        return self.render_all((template_id,), context)[template_id]

    def render_all(self, ids: tuple[str, ...], context: Mapping[str, Any]) -> dict[str, str]:
        """Render several templates from one context (prepared once, see ``prepare``)."""
        shared = self.prepare(context)
        return {tid: self.render_prepared(tid, shared) for tid in ids}

    @staticmethod
    def prepare(context: Mapping[str, Any]) -> dict[str, Any]:
        """The context merged with the environment's globals, to be shared by templates.

        Shared, Jinja2 skips copying the context per template, which is most of the cost
        of a short template.  A template's own top-level ``{% set %}`` still writes only to
        its own context, so templates cannot leak variables into each other.
        """
        return {**_ENV.globals, **context}

    def render_prepared(self, template_id: str, shared: dict[str, Any]) -> str:
        template = self._compiled.get(template_id)
        if template is None:
            raise TemplateProblem(template_id, "no such template")
        token = CURRENT.set(Budget())
        try:
            pieces, size = [], 0
            for piece in template.root_render_func(template.new_context(shared, shared=True)):
                size += len(piece)
                if size > MAX_TEXT:
                    raise BoundExceeded(f"the rendered text is longer than {MAX_TEXT:,} characters")
                pieces.append(piece)
            text = _ENV.concat(pieces)
        except TemplateError as exc:
            raise TemplateProblem(template_id, str(exc)) from exc
        except Exception as exc:  # 1/0, int('x'), deep recursion …: the template's fault
            raise TemplateProblem(template_id, f"{type(exc).__name__}: {exc}") from exc
        finally:
            CURRENT.reset(token)
        return " ".join(text.split())
