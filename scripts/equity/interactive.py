"""Interactive rolling model selection page (selection.html): the model chosen each month with
its trailing measure, beside every candidate's; written packed (ipsw9.interactive.pack_page)
to fit the report."""

from __future__ import annotations

import argparse
from pathlib import Path

from ipsw9.cli import configure_logging
from ipsw9.equity.interactive import selection_page
from ipsw9.equity.tables import ROLLING_SELECTION, WALK_FORWARD
from ipsw9.interactive import pack_page
from ipsw9.io import atomic_path, read_json, read_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--selection", required=True, help="rolling_selection.parquet")
    ap.add_argument("--walk-forward", required=True, help="walk_forward.parquet")
    ap.add_argument("--info", required=True, help="adaptive_info.json (lookback and measure)")
    ap.add_argument("--html", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    info = read_json(a.info)
    page = pack_page(selection_page(read_table(a.selection, ROLLING_SELECTION),
                                    read_table(a.walk_forward, WALK_FORWARD),
                                    int(info["selection_lookback"]),
                                    str(info["selection_measure"])),
                     "Rolling model selection")
    with atomic_path(a.html) as tmp:
        Path(tmp).write_text(page, encoding="utf-8")
    log.info("wrote %s (%.2f MiB)", a.html, len(page.encode()) / 2**20)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
