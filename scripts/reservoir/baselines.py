"""Single-attribute least-squares baselines (methods baseline:<attribute>), leave-one-well-out."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging
from ipsw9.io import read_json, write_table
from ipsw9.reservoir.evaluation import single_attribute_baselines
from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA, read_dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--predictions", required=True)
    ap.add_argument("--scores", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    res = single_attribute_baselines(read_dataset(args.dataset, read_json(args.meta)))
    nested = res.scores[res.scores["protocol"] == "nested"]
    for m, r in nested.groupby("method")["correlation"].mean().items():
        log.info("%s: mean per-well correlation %.3f", m, r)
    write_table(res.predictions, args.predictions, PREDICTIONS_SCHEMA)
    write_table(res.scores, args.scores, SCORES_SCHEMA)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
