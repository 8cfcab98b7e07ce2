"""The layer contracts in ``.importlinter`` hold, and ``make lint`` fails when one is broken.

ARCHITECTURE.md states the contracts; ``make lint`` checks them with import-linter.  These
tests run the same checks, so the suite (and CI, which runs ``make test``) keeps them too,
and they break a copy of the package on purpose to show the check names what is wrong.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LINT_IMPORTS = BIN / "lint-imports"
IGNORE = shutil.ignore_patterns("__pycache__", "*.egg-info", ".mypy_cache", ".ruff_cache")


def _copy_repo(dest: Path) -> Path:
    """The files ``make lint`` reads, copied with their times (so make installs nothing)."""
    for name in ("backend", "tests", "bench", "tools"):
        shutil.copytree(ROOT / name, dest / name, ignore=IGNORE)
    for name in ("Makefile", "pyproject.toml", ".importlinter"):
        shutil.copy2(ROOT / name, dest / name)
    return dest


def _env(package_root: Path) -> dict[str, str]:
    # The copy's package comes first on the path, ahead of the editable install.
    return {**os.environ, "PYTHONPATH": str(package_root / "backend")}


def _lint_imports(cwd: Path, *contracts: str) -> subprocess.CompletedProcess[str]:
    args = [str(LINT_IMPORTS), "--no-logo", "--no-cache", "--config", str(cwd / ".importlinter")]
    for c in contracts:
        args += ["--contract", c]
    return subprocess.run(args, cwd=cwd, env=_env(cwd), capture_output=True, text=True, timeout=300)


def test_the_tree_keeps_every_contract() -> None:
    result = _lint_imports(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def test_make_lint_fails_on_an_upward_import_and_names_it(tmp_path: Path) -> None:
    repo = _copy_repo(tmp_path)
    probe = repo / "backend" / "trustscout" / "store" / "upward_probe.py"
    probe.write_text('"""A store module reaching up into export (not allowed)."""\n\n'
                     "from trustscout.export.writers import cell\n\n__all__ = [\"cell\"]\n")
    venv = BIN.parent
    result = subprocess.run(
        ["make", "--no-print-directory", "-o", "install", "-o", f"{venv}/.installed", "lint",
         f"VENV={venv}"],
        cwd=repo, env=_env(repo), capture_output=True, text=True, timeout=600,
    )
    out = result.stdout + result.stderr
    assert result.returncode != 0, out
    assert "trustscout.store is not allowed to import trustscout.export" in out
    assert "trustscout.store.upward_probe -> trustscout.export.writers (l.3)" in out


@pytest.mark.parametrize(
    ("module", "source", "contract", "named"),
    [
        # domain reads the clock: the domain must stay deterministic.
        ("domain/clock_probe.py", "import time\n\nNOW = time.time()\n", "domain-pure",
         "trustscout.domain.clock_probe -> time"),
        # a router doing the robot's work itself instead of calling a service.
        ("web/robot_probe.py", "from trustscout.domain.belief import posterior\n\n__all__ = [\"posterior\"]\n",
         "routers-thin", "trustscout.web.robot_probe -> trustscout.domain.belief"),
        # SQL outside store/.
        ("services/sql_probe.py", "from sqlalchemy import select\n\n__all__ = [\"select\"]\n",
         "store-owns-database", "trustscout.services.sql_probe -> sqlalchemy"),
        # a new top-level module nobody placed in the stack.
        ("unplaced_probe.py", "X = 1\n", "layers", "trustscout.unplaced_probe"),
    ],
)
def test_each_contract_names_the_import_that_breaks_it(
    tmp_path: Path, module: str, source: str, contract: str, named: str
) -> None:
    shutil.copytree(ROOT / "backend" / "trustscout", tmp_path / "backend" / "trustscout", ignore=IGNORE)
    shutil.copy2(ROOT / ".importlinter", tmp_path / ".importlinter")
    (tmp_path / "backend" / "trustscout" / module).write_text(source)
    result = _lint_imports(tmp_path, contract)
    assert result.returncode != 0, result.stdout
    assert named in result.stdout


def test_a_new_cycle_between_config_modules_is_refused(tmp_path: Path) -> None:
    """learning.py and schema.py imported each other; the acyclic contract keeps them apart."""
    shutil.copytree(ROOT / "backend" / "trustscout", tmp_path / "backend" / "trustscout", ignore=IGNORE)
    shutil.copy2(ROOT / ".importlinter", tmp_path / ".importlinter")
    learning = tmp_path / "backend" / "trustscout" / "study" / "config" / "learning.py"
    learning.write_text(learning.read_text() + "\nfrom trustscout.study.config.schema import StudyConfig  # noqa\n")
    result = _lint_imports(tmp_path, "acyclic")
    assert result.returncode != 0, result.stdout
    assert ".learning -> .schema" in result.stdout or ".schema -> .learning" in result.stdout
