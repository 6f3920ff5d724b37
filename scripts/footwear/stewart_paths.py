"""Section 2.3: the heel-toe path executed through waypoints from three platform origins."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.stewart import stewart_study
from ipsw9.footwear.tables import STEWART_SCHEMA, read_path
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--path", required=True, help="movement path (CSV or Parquet)")
    ap.add_argument("--table", required=True, help="stewart_paths.parquet")
    ap.add_argument("--json", required=True, help="stewart.json")
    args = ap.parse_args(argv)
    configure_logging()
    table, doc = stewart_study(read_path(args.path), **args.params)
    write_table(table, args.table, STEWART_SCHEMA)
    write_json(doc, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
