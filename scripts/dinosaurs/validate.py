"""Validate the measurement table (CSV or Parquet); optionally drop and log bad rows."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs.data import DROPPED, MEASUREMENTS, clean_measurements
from ipsw9.io import read_table, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--measurements", required=True,
                        help="measurement table (.csv or .parquet)")
    parser.add_argument("--valid", required=True, help="validated table (.parquet)")
    parser.add_argument("--dropped", required=True, help="rows dropped, with reasons (.parquet)")
    args = parser.parse_args(argv)
    log = configure_logging()
    raw = read_table(args.measurements)  # validated below, after the optional dropping
    clean, dropped = clean_measurements(raw, source=args.measurements,
                                        drop_bad_rows=args.params["drop_bad_rows"])
    write_table(clean, args.valid, MEASUREMENTS)
    write_table(dropped.astype({"taxon": object}), args.dropped, DROPPED)
    log.info("%s: %d valid rows, %d dropped", args.measurements, len(clean), len(dropped))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
