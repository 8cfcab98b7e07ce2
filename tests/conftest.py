"""Shared test configuration: paths to the shipped configs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

#: Tests pass a secret: every server they start, every CLI they run and every token they mint
#: share it through the environment (the server would otherwise use var/dev-secret).
TEST_SECRET = "trustscout-test-secret-0123456789"
os.environ["TRUSTSCOUT_SECRET"] = TEST_SECRET

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "experiment_configs"


@pytest.fixture(scope="session")
def wang2016_path() -> Path:
    return CONFIGS / "wang2016.yaml"
