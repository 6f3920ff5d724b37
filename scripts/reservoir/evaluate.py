"""Leave-one-well-out of one method under the nested and the chapter's tuning protocol."""

from __future__ import annotations

import argparse
import time

from threadpoolctl import threadpool_limits

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, write_json, write_table
from ipsw9.reservoir.data import Dataset
from ipsw9.reservoir.evaluation import evaluate_method
from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA, read_dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--method", required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--predictions", required=True)
    ap.add_argument("--scores", required=True)
    ap.add_argument("--chosen", required=True, help="chosen hyperparameters (.json)")
    ap.add_argument("--threads", type=int, default=1,
                    help="BLAS threads (the rule's threads; oversubscribed BLAS is 20x slower)")
    args = ap.parse_args(argv)
    log = configure_logging()
    ds: Dataset = read_dataset(args.dataset, read_json(args.meta))
    t0 = time.perf_counter()
    with threadpool_limits(limits=args.threads):
        res = evaluate_method(ds, args.method, args.params["tuning"],
                              args.params["criterion"])
    elapsed = time.perf_counter() - t0
    means = res.scores.groupby("protocol")["correlation"].mean().to_dict()
    log.info("%s: mean per-well correlation nested %.3f, chapter %.3f (%.1f s)", args.method,
             means["nested"], means["chapter"], elapsed)
    write_table(res.predictions, args.predictions, PREDICTIONS_SCHEMA)
    write_table(res.scores, args.scores, SCORES_SCHEMA)
    write_json({"method": args.method, **res.params}, args.chosen)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
