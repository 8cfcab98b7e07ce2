"""Shared test configuration: paths to the shipped configs."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "experiment_configs"


@pytest.fixture(scope="session")
def wang2016_path() -> Path:
    return CONFIGS / "wang2016.yaml"
