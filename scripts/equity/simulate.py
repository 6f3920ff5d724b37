"""Seeded synthetic equity panel with planted factor premia (the default input of chapter 4)."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.panel import simulate_equity
from ipsw9.equity.tables import TRUTH
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--panel", required=True, help="output long panel (Parquet)")
    parser.add_argument("--truth", required=True, help="output planted premia (Parquet)")
    parser.add_argument("--meta", required=True, help="output generator parameters (JSON)")
    args = parser.parse_args(argv)
    log = configure_logging()
    frame, truth, meta = simulate_equity(**args.params)
    write_table(frame, args.panel)
    write_table(truth, args.truth, TRUTH)
    write_json(meta, args.meta)
    log.info("simulated %d rows: %d stocks x %d factors x %d forecast months",
             len(frame), meta["n_assets"], meta["n_factors"], meta["n_months"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
