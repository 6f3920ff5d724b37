"""results/reservoir/claims.parquet: chapter 5's claims ledger, and per-well detrended scores."""

from __future__ import annotations

import argparse

import pandas as pd

from ipsw9.claims import write_ledger
from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, read_table, write_table
from ipsw9.provenance import data_kind
from ipsw9.reservoir.claims import chapter_claims
from ipsw9.reservoir.evaluation import detrended_scores, training_size_curve
from ipsw9.reservoir.tables import (
    DETRENDED_SCHEMA,
    PREDICTIONS_SCHEMA,
    SCORES_SCHEMA,
    SIZE_CURVE_SCHEMA,
    read_dataset,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--scores", required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--size-curve", required=True, help="GRNN vs RBFN by training points")
    ap.add_argument("--predictions", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--chosen", nargs="*", default=[])
    ap.add_argument("--detrended", required=True)
    ap.add_argument("--claims", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    meta = read_json(args.meta)
    chosen = {c["method"]: c for c in map(read_json, args.chosen)}
    det = detrended_scores(read_table(args.predictions, PREDICTIONS_SCHEMA))
    write_table(det, args.detrended, DETRENDED_SCHEMA)
    curve = None
    if {"grnn", "rbfn_exact"} <= set(chosen):
        p = args.params
        curve = training_size_curve(
            read_dataset(args.dataset, meta), [int(n) for n in p["training_sizes"]],
            grnn_sigma=chosen["grnn"]["chapter"]["best"]["sigma"],
            rbf_sigma=float(chosen["rbfn_exact"]["chapter"]["best"]["sigma"]),
            seeds=tuple(range(int(p["size_seeds"]))))
    write_table(curve if curve is not None else
                pd.DataFrame(columns=SIZE_CURVE_SCHEMA.names), args.size_curve,
                SIZE_CURVE_SCHEMA)
    claims = chapter_claims(read_table(args.scores, SCORES_SCHEMA), det, chosen,
                            data=data_kind(meta["synthetic"]),
                            size_curve=curve)
    write_ledger(claims, args.claims, log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
