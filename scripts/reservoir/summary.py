"""results/reservoir/summary.json: per-method LOWO scores under both protocols, the optimism of
the chapter's protocol, the chapter's published averages (other data) and provenance."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_table
from ipsw9.provenance import write_summary
from ipsw9.reservoir.evaluation import PUBLISHED_MEAN_CORRELATION
from ipsw9.reservoir.summary import headline
from ipsw9.reservoir.tables import SCORES_SCHEMA, TRUTH_SCHEMA, read_dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--scores", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--chosen", nargs="+", required=True)
    ap.add_argument("--truth-table", default=None)
    ap.add_argument("--inputs", nargs="*", default=[])
    ap.add_argument("--out", required=True)
    ap.add_argument("--skipped", type=json.loads, default={},
                    help='JSON {method: reason} of configured methods that were not run')
    args = ap.parse_args(argv)
    configure_logging()
    with open(args.meta) as fh:
        meta = json.load(fh)
    scores = read_table(args.scores, SCORES_SCHEMA)
    chosen = {}
    for p in args.chosen:
        with open(p) as fh:
            c = json.load(fh)
        chosen[c["method"]] = c
    truth = None
    if args.truth_table:
        tt = read_table(args.truth_table, TRUTH_SCHEMA)
        ds = read_dataset(args.dataset, meta).table
        m = ds.merge(tt, on=["well", "time_ms"], how="inner")
        r = m.groupby("well").apply(
            lambda g: np.corrcoef(g["target"], g["velocity_bandlimited"])[0, 1],
            include_groups=False)
        truth = {"resolution_ceiling_mean_correlation": float(r.mean()),
                 "note": "per-well correlation of the target with the velocity a noise-free "
                         "band-limited inversion recovers: no method using the seismic can "
                         "expect much more"}
    head = headline(scores, meta, chosen, truth)
    head["skipped_methods"] = dict(args.skipped)
    head["published_mean_correlation"] = {
        **PUBLISHED_MEAN_CORRELATION,
        "note": "proceedings chapter 5, 12 wells and 855 samples of Hampson-Russell's data: "
                "other data, not comparable number for number"}
    write_summary(args.out, head, chapter="reservoir", inputs=[*args.inputs, args.dataset],
                  config=args.params, synthetic=bool(meta["synthetic"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
