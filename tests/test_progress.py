"""Progress lines of long loops: the loop's items unchanged, lines in the log."""

from __future__ import annotations

import logging

from ipsw9.progress import progress


def test_progress_yields_every_item_and_logs_the_end(caplog):
    with caplog.at_level(logging.INFO, logger="ipsw9.progress"):
        out = list(progress(range(5), label="folds", every_s=0.0))
    assert out == [0, 1, 2, 3, 4]
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 5 and lines[-1].startswith("folds: 5/5 (100 %)")
    assert "left" in lines[0] and "left" not in lines[-1]


def test_progress_is_quiet_between_intervals(caplog):
    with caplog.at_level(logging.INFO, logger="ipsw9.progress"):
        list(progress(iter(range(1000)), total=1000, label="months", every_s=3600))
    assert [r.getMessage()[:16] for r in caplog.records] == ["months: 1000/100"]
