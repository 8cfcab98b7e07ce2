"""tools/module_size.py: the house limit of 450 lines a module, checked by ``make lint``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "module_size.py"


def _run(*paths: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(TOOL), *map(str, paths)], capture_output=True, text=True,
                          timeout=120)


def test_every_module_of_the_tree_is_within_the_limit() -> None:
    result = _run(ROOT / "backend", ROOT / "tests", ROOT / "bench", ROOT / "tools")
    assert result.returncode == 0, result.stdout


def test_a_module_over_450_lines_fails_and_is_named(tmp_path: Path) -> None:
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "fine.py").write_text("x = 1\n" * 450)
    (pkg / "long.py").write_text("x = 1\n" * 451)
    result = _run(pkg)
    assert result.returncode == 1
    assert f"{pkg / 'long.py'}: 451 lines" in result.stdout
    assert "fine.py" not in result.stdout


def test_a_mistyped_path_is_an_error_not_a_pass(tmp_path: Path) -> None:
    result = _run(tmp_path / "no-such-folder")
    assert result.returncode == 2
    assert "no such path" in result.stderr
