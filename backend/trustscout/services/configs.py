"""Parsed study configs, cached per content hash (versions are immutable)."""

from __future__ import annotations

from typing import Any

from trustscout.study.config.schema import StudyConfig
from trustscout.study.flow import Plan

_CACHE: dict[str, tuple[StudyConfig, Plan]] = {}


def config_for(content_hash: str, config_json: dict[str, Any]) -> tuple[StudyConfig, Plan]:
    hit = _CACHE.get(content_hash)
    if hit is None:
        cfg = StudyConfig.model_validate(config_json)
        hit = (cfg, Plan.of(cfg))
        _CACHE[content_hash] = hit
    return hit
