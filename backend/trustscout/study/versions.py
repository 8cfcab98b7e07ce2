"""A stored study version's parsed config and plan, cached per content hash.

Versions are immutable, so a hash names one config for ever: every request, export and
console page of a study parses its YAML-born JSON once per process.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from trustscout.study.config.schema import StudyConfig
from trustscout.study.flow import Plan

_CACHE: dict[str, tuple[StudyConfig, Plan]] = {}


def cached(content_hash: str | None) -> tuple[StudyConfig, Plan] | None:
    return _CACHE.get(content_hash) if content_hash else None


def config_for(content_hash: str, config_json: dict[str, Any] | Callable[[], dict[str, Any]]
               ) -> tuple[StudyConfig, Plan]:
    """``config_json`` may be a callable, so the stored JSON is read only on a cache miss."""
    hit = _CACHE.get(content_hash)
    if hit is None:
        data = config_json() if callable(config_json) else config_json
        cfg = StudyConfig.model_validate(data, context={"stored": True})
        hit = (cfg, Plan.of(cfg))
        _CACHE[content_hash] = hit
    return hit
