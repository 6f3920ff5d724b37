"""Gather the per-method predictions and scores into results/reservoir/{predictions,scores}."""

from __future__ import annotations

import argparse
import json
import logging

import pandas as pd

from ipsw9.cli import configure_logging
from ipsw9.io import read_table, write_table
from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--method-predictions", nargs="+", required=True,
                    help="each method's (and the baselines') predictions")
    ap.add_argument("--method-scores", nargs="+", required=True)
    ap.add_argument("--predictions", required=True, help="all predictions (.parquet)")
    ap.add_argument("--scores", required=True, help="all scores (.parquet)")
    ap.add_argument("--skipped", type=json.loads, default={},
                    help='JSON {method: reason} of configured methods that were not run')
    args = ap.parse_args(argv)
    configure_logging()
    for method, reason in args.skipped.items():
        logging.getLogger("ipsw9").warning("method %s was not run: %s", method, reason)
    preds = pd.concat([read_table(p, PREDICTIONS_SCHEMA) for p in args.method_predictions],
                      ignore_index=True)
    scores = pd.concat([read_table(p, SCORES_SCHEMA) for p in args.method_scores],
                       ignore_index=True)
    write_table(preds, args.predictions, PREDICTIONS_SCHEMA)
    write_table(scores, args.scores, SCORES_SCHEMA)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
