"""Interactive per-well logs page (logs.html): true vs leave-one-well-out prediction, by well,
method and tuning protocol; written packed (ipsw9.interactive.pack_page) to fit the report."""

from __future__ import annotations

import argparse
from pathlib import Path

from ipsw9.cli import configure_logging
from ipsw9.interactive import pack_page
from ipsw9.io import atomic_path, read_json, read_table
from ipsw9.reservoir.interactive import logs_page
from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--predictions", required=True)
    ap.add_argument("--scores", required=True)
    ap.add_argument("--meta", required=True, help="dataset.json (target name, synthetic flag)")
    ap.add_argument("--html", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    meta = read_json(a.meta)
    page = pack_page(logs_page(read_table(a.predictions, PREDICTIONS_SCHEMA),
                               read_table(a.scores, SCORES_SCHEMA), target=str(meta["target"]),
                               synthetic=bool(meta["synthetic"])),
                     "Reservoir per-well logs")
    with atomic_path(a.html) as tmp:
        Path(tmp).write_text(page, encoding="utf-8")
    log.info("wrote %s (%.2f MiB)", a.html, len(page.encode()) / 2**20)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
