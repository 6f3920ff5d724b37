"""Progress lines for long loops, written to the job's log (the ``ipsw9`` logger).

A Snakemake job is silent on the console until it ends; its log (``results/logs/...``) is where
a user looks (``tail -f``) to see how far a long step is.  :func:`progress` wraps an iterable and
logs ``label: i/n (p %), elapsed, about T left`` at most every ``every_s`` seconds, and at the
end.  It only logs: the loop's results never depend on it.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")
log = logging.getLogger("ipsw9.progress")


def _fmt(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


def progress(items: Iterable[T], total: int | None = None, label: str = "progress",
             every_s: float = 10.0) -> Iterator[T]:
    """Yield from ``items``, logging how far the loop is at most every ``every_s`` seconds."""
    if total is None:
        try:
            total = len(items)  # type: ignore[arg-type]
        except TypeError:
            total = None
    start = last = time.monotonic()
    i = 0
    for i, item in enumerate(items, start=1):
        yield item
        now = time.monotonic()
        if now - last >= every_s or (total is not None and i == total):
            last = now
            done = f"{i}/{total} ({100 * i / total:.0f} %)" if total else f"{i}"
            left = (f", about {_fmt((now - start) / i * (total - i))} left"
                    if total and i < total else "")
            log.info("%s: %s, %s elapsed%s", label, done, _fmt(now - start), left)
