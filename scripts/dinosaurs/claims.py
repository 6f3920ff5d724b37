"""results/dinosaurs/claims.parquet: chapter 1's claims ledger, and the hip/bone sweep."""

from __future__ import annotations

import argparse

from ipsw9.claims import write_ledger
from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs import tail as tl
from ipsw9.dinosaurs.claims import chapter_claims
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.tables import (
    CLAIMS,
    CONVERGENCE,
    INVARIANTS,
    MODE_SHAPES,
    SCALING,
    SIMULATION,
    SWEEP,
    SYNCHRONY,
    TESTS,
)
from ipsw9.io import read_table, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    for name in ("measurements", "verbal", "tests", "scaling", "invariants", "synchrony",
                 "convergence", "shapes", "simulation", "sweep", "claims"):
        parser.add_argument(f"--{name}", required=True)
    parser.add_argument("--data", required=True, choices=["synthetic", "real"])
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    tail = p["tail"]
    sweep = tl.synchrony_sweep(
        read_table(args.measurements, MEASUREMENTS), tl.tail_material(tail),
        tail["hip_factors"], tail["sweep_column_fractions"], n_blocks=tail["n_blocks"],
        band=tail["synchrony_band"])
    write_table(sweep, args.sweep, SWEEP)
    claims = chapter_claims(
        read_table(args.verbal, CLAIMS), read_table(args.tests, TESTS),
        read_table(args.scaling, SCALING), read_table(args.invariants, INVARIANTS),
        read_table(args.synchrony, SYNCHRONY), sweep, read_table(args.convergence, CONVERGENCE),
        read_table(args.shapes, MODE_SHAPES), data=args.data, alpha=p["alpha"],
        simulation=read_table(args.simulation, SIMULATION))
    write_ledger(claims, args.claims, log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
