"""Sections 2.2 and 2.5 on the simulated robot: Jacobian (2.1) with and without slip,
irreversibility, Newton/Broyden force control and path optimisation with counted runs."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.force_control import force_control_study
from ipsw9.footwear.tables import FORCE_SCHEMA, read_path
from ipsw9.io import read_json, write_json, write_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--path", required=True, help="movement path (CSV or Parquet)")
    ap.add_argument("--elastic", required=True,
                    help="elastic_block.json: the sole's shear-to-compression stiffness")
    ap.add_argument("--table", required=True, help="force_control.parquet")
    ap.add_argument("--json", required=True, help="force_control.json")
    args = ap.parse_args(argv)
    log = configure_logging()
    ratio = read_json(args.elastic)["shear_to_compression_stiffness"]
    log.info("sole k_t / k_n = %.4f (elastic block)", ratio)
    table, doc = force_control_study(read_path(args.path), shear_ratio=ratio, **args.params)
    write_table(table, args.table, FORCE_SCHEMA)
    write_json(doc, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
