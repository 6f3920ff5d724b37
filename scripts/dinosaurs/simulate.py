"""Draw the default synthetic measurement table (rule simulate_dinosaurs) and its truth."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs.data import MEASUREMENTS, group_models, simulate_measurements
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--table", required=True, help="measurements table (.parquet)")
    parser.add_argument("--truth", required=True, help="planted truth (.json)")
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    table, truth = simulate_measurements(
        {"biped": p["n_biped"], "quadruped": p["n_quadruped"]}, seed=p["seed"],
        models=group_models(p["models"]))
    write_table(table, args.table, MEASUREMENTS)
    write_json(truth, args.truth)
    log.info("wrote %d synthetic taxa to %s (truth in %s)", len(table), args.table, args.truth)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
