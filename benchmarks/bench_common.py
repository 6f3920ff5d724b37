"""Shared helpers of the benchmark scripts (imported by name: a script's own folder is first
on ``sys.path`` when it is run as ``python benchmarks/<script>.py``)."""

from __future__ import annotations

import time
from collections.abc import Callable


def best(fn: Callable[[], object], repeat: int = 3) -> float:
    """Wall seconds of the fastest of ``repeat`` calls of ``fn`` (the least disturbed run on
    a shared machine)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)
