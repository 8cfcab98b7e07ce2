"""Timing helpers: medians and percentiles of many repeats, machine notes."""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable


def repeat(fn: Callable[[], object], n: int, warmup: int = 20) -> list[float]:
    """Seconds per call for ``n`` calls after ``warmup`` calls."""
    for _ in range(warmup):
        fn()
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def summary(samples: list[float], unit: float = 1e-3, label: str = "ms") -> str:
    s = sorted(samples)
    p99 = s[min(len(s) - 1, int(0.99 * len(s)))]
    return (
        f"median {statistics.median(s) / unit:.4f} {label}, p99 {p99 / unit:.4f} {label}, "
        f"n={len(s)}"
    )


def machine() -> str:
    return (
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, {platform.system()} {platform.release()}"
    )
