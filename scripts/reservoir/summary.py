"""results/reservoir/summary.json: per-method LOWO scores under both protocols, the optimism of
the chapter's protocol, the chapter's published averages (other data) and provenance."""

from __future__ import annotations

import argparse
import json

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, read_table
from ipsw9.provenance import write_summary
from ipsw9.reservoir.summary import headline, resolution_ceiling
from ipsw9.reservoir.tables import (
    PUBLISHED_MEAN_CORRELATION,
    SCORES_SCHEMA,
    TRUTH_SCHEMA,
    read_dataset,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--scores", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--chosen", nargs="+", required=True)
    ap.add_argument("--truth-table", default=None)
    ap.add_argument("--data", nargs="*", default=[], help="the user's input file")
    ap.add_argument("--summary", required=True)
    ap.add_argument("--skipped", type=json.loads, default={},
                    help='JSON {method: reason} of configured methods that were not run')
    args = ap.parse_args(argv)
    configure_logging()
    meta = read_json(args.meta)
    scores = read_table(args.scores, SCORES_SCHEMA)
    chosen = {c["method"]: c for c in map(read_json, args.chosen)}
    truth = None
    if args.truth_table:
        truth = resolution_ceiling(read_dataset(args.dataset, meta).table,
                                   read_table(args.truth_table, TRUTH_SCHEMA))
    head = headline(scores, meta, chosen, truth)
    head["skipped_methods"] = dict(args.skipped)
    head["published_mean_correlation"] = {
        **PUBLISHED_MEAN_CORRELATION,
        "note": "proceedings chapter 5, 12 wells and 855 samples of Hampson-Russell's data: "
                "other data, not comparable number for number"}
    write_summary(args.summary, head, chapter="reservoir", inputs=[*args.data, args.dataset],
                  config=args.params, synthetic=bool(meta["synthetic"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
