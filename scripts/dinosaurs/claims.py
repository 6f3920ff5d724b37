"""results/dinosaurs/claims.parquet: chapter 1's claims ledger, and the hip/bone sweep."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ipsw9.claims import write_ledger
from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs import tail as tl
from ipsw9.dinosaurs.claims import chapter_claims
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.tables import (
    CLAIMS,
    CONVERGENCE,
    INVARIANTS,
    SCALING,
    SWEEP,
    SYNCHRONY,
    TESTS,
)
from ipsw9.io import read_table, write_table

sys.path.insert(0, str(Path(__file__).parent))
from tail_modes import material


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--table", required=True)
    parser.add_argument("--verbal", required=True)
    parser.add_argument("--tests", required=True)
    parser.add_argument("--scaling", required=True)
    parser.add_argument("--invariants", required=True)
    parser.add_argument("--synchrony", required=True)
    parser.add_argument("--convergence", required=True)
    parser.add_argument("--data", required=True, choices=["synthetic", "real"])
    parser.add_argument("--sweep", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    tail = p.get("tail", {})
    sweep = tl.synchrony_sweep(
        read_table(args.table, MEASUREMENTS), material(tail),
        [float(h) for h in tail.get("hip_factors", [1.0, 0.0])],
        [float(c) for c in tail.get("sweep_column_fractions", [tail.get("column_fraction",
                                                                          0.35)])],
        n_blocks=int(tail.get("n_blocks", 40)), band=float(tail.get("synchrony_band", 0.2)))
    write_table(sweep, args.sweep, SWEEP)
    claims = chapter_claims(
        read_table(args.verbal, CLAIMS), read_table(args.tests, TESTS),
        read_table(args.scaling, SCALING), read_table(args.invariants, INVARIANTS),
        read_table(args.synchrony, SYNCHRONY), sweep, read_table(args.convergence, CONVERGENCE),
        data=args.data, alpha=float(p.get("alpha", 0.05)))
    write_ledger(claims, args.out, log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
