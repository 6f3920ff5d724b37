"""Overfitting controls over a grid of candidate weightings searched in-sample (Genus' practice):
deflated Sharpe ratio, PBO by CSCV, Hansen SPA and White's reality check."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.evaluation import overfitting_controls
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import PBO_TABLE, WEIGHTS
from ipsw9.io import read_table, write_json, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--panel", required=True)
    parser.add_argument("--weights", required=True, help="weights.parquet of the fitted models")
    parser.add_argument("--pbo", required=True, help="output CSCV logits (Parquet)")
    parser.add_argument("--info", required=True, help="output summary (JSON)")
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    res = overfitting_controls(design(load_panel(args.panel), winsor=p["winsor"]),
                               read_table(args.weights, WEIGHTS), split=p["split"],
                               strategy=p["strategy"], overfit=p["overfit"])
    write_table(res.pbo, args.pbo, PBO_TABLE)
    write_json(res.info, args.info)
    log.info("DSR %.3f, PBO %.3f, SPA p %.3f", res.info["deflated_sharpe_ratio"],
             res.info["pbo"], res.info["train_spa"]["spa_pvalue"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
