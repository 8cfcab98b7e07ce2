"""Recipe "Add a survey item type" (ARCHITECTURE.md): the files it names are all there is.

A new item type cannot be added on a live registry (the type is part of the config schema,
a ``Literal`` pydantic checks), so this test keeps the recipe's list of files true instead:
every module that knows item types by name is one the recipe tells you to edit, and the
archive's codebook takes its list of types from the one declaration.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import get_args

from trustscout.export import tables
from trustscout.study.config import surveys

ROOT = Path(__file__).resolve().parents[2]
#: The recipe's files (ARCHITECTURE.md), relative to the repository.
RECIPE = {
    "backend/trustscout/study/config/surveys.py",   # its name, shape and what the browser is told
    "backend/trustscout/study/answers.py",          # which answers it accepts
    "frontend/static/js/survey.js",                 # how the browser draws it
    "backend/trustscout/sim/answers.py",            # how a simulated participant answers it
}
#: Names only the generic item types have (``text`` and ``choice`` are ordinary words).
GENERIC = re.compile(r"""["'](likert|tlx|slider|numeric)["']""")


def _sources() -> list[Path]:
    return [*(ROOT / "backend").rglob("*.py"), *(ROOT / "frontend").rglob("*.js"),
            *(ROOT / "frontend").rglob("*.html")]


def test_only_the_recipes_files_know_item_types_by_name() -> None:
    knowing = {str(p.relative_to(ROOT)) for p in _sources() if GENERIC.search(p.read_text("utf-8"))}
    assert knowing == RECIPE


def test_the_codebook_lists_exactly_the_declared_item_types() -> None:
    column = next(c for c in tables.survey_responses() if c.name == "item_type")
    assert set(column.allowed) == set(get_args(surveys.ItemType)) | {"question"}
    assert "sensor_estimate" in column.allowed and len(column.allowed) == len(set(column.allowed))
