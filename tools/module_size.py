"""Fail when a Python module grows past the house limit (``make lint`` runs this).

    python tools/module_size.py backend tests bench      # exit 1 naming each module over

A module that long holds more than one thing: split it by what it holds (ARCHITECTURE.md),
as ``domain/robot.py`` (the robot) and ``domain/robot_types.py`` (its values) were.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from pathlib import Path

MAX_LINES = 450


def line_count(path: Path) -> int:
    with path.open("rb") as f:
        return sum(1 for _ in f)


def oversized(roots: Iterable[Path], limit: int = MAX_LINES) -> Iterator[tuple[Path, int]]:
    for root in roots:
        files = [root] if root.is_file() else sorted(root.rglob("*.py"))
        for path in files:
            n = line_count(path)
            if n > limit:
                yield path, n


def main(argv: list[str]) -> int:
    roots = [Path(a) for a in argv] or [Path("backend")]
    missing = [r for r in roots if not r.exists()]
    if missing:
        print(f"module_size: no such path: {', '.join(map(str, missing))}", file=sys.stderr)
        return 2
    bad = list(oversized(roots))
    for path, n in bad:
        print(f"{path}: {n} lines, over the limit of {MAX_LINES}: split it by what it holds")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
