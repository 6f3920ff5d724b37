"""Overfitting controls over a grid of candidate weightings searched in-sample (Genus' practice):
deflated Sharpe ratio, PBO by CSCV, Hansen SPA and White's reality check."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
from scipy.stats import kurtosis, skew

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.backtest import index_returns, scores, top_quantile_weights
from ipsw9.equity.overfit import deflated_sharpe_ratio, pbo_cscv, spa_tests
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import WEIGHTS, split_rows
from ipsw9.io import Column, TableSchema, read_table, write_json, write_table

PBO_TABLE = TableSchema((Column("split", "int"), Column("logit", "float"),
                         Column("is_best", "int"), Column("oos_sharpe", "float")),
                        allow_extra=False)


LINEARISED = {"nn": "nn_linearised"}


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
    op, st = p["overfit"], p["strategy"]
    d = design(load_panel(args.panel), winsor=p["winsor"])
    tr, te = split_rows(d.n_months, p["split"]["train_months"], p["split"]["test_months"])
    rng = np.random.default_rng(int(op["seed"]))
    K = len(d.factor_names)
    wt = read_table(args.weights, WEIGHTS)
    models = wt.pivot(index="model", columns="factor", values="weight")[list(d.factor_names)]
    # The candidate set of DSR / CSCV / SPA is Genus' pre-specified grid only.  The fitted models
    # were estimated on all training months, so inside CSCV their "out-of-sample" half is in
    # sample: they would always be the in-sample best and rank top out of sample (PBO = 0,
    # DSR = 1 by construction, whatever their test performance).  They are reported beside it.
    # The network enters here through its weights table row: d yhat / dx at x = 0, a linear
    # weighting, not the network's nonlinear scores -- so it is named for what it is.
    fitted = [LINEARISED.get(m, m) for m in models.index]
    n_grid = int(op["n_candidates"])
    grid = np.vstack([rng.uniform(-1, 1, (n_grid, K)), models.to_numpy()])
    labels = [f"grid_{i}" for i in range(n_grid)] + list(models.index)

    def excess(rows: slice) -> tuple[np.ndarray, np.ndarray]:
        part = d.slice(rows)
        w = top_quantile_weights(scores(part.X, grid), part.valid, st["quantile"])
        port = (w * part.R).sum(-1)  # (C, T): every candidate in one array operation
        return port, index_returns(part.R, part.valid)

    port_all_tr, idx_tr = excess(tr)
    port_all_te, idx_te = excess(te)
    ex_all_tr, ex_all_te = port_all_tr - idx_tr, port_all_te - idx_te
    sr_all_tr = ex_all_tr.mean(1) / ex_all_tr.std(1, ddof=1)
    sr_all_te = ex_all_te.mean(1) / ex_all_te.std(1, ddof=1)
    port_tr, port_te = port_all_tr[:n_grid], port_all_te[:n_grid]
    ex_tr = port_tr - idx_tr
    sr = ex_tr.mean(1) / ex_tr.std(1, ddof=1)
    best = int(np.argmax(sr))
    T = ex_tr.shape[1]
    dsr, sr0 = deflated_sharpe_ratio(sr[best], T, float(skew(ex_tr[best])),
                                     float(kurtosis(ex_tr[best], fisher=False)), len(sr),
                                     float(sr.var(ddof=1)))
    pbo = pbo_cscv(ex_tr.T, n_blocks=int(op["pbo_blocks"]))
    spa = spa_tests(idx_tr, port_tr.T, block_size=int(op["block_size"]),
                    reps=int(op["spa_reps"]), seed=int(op["seed"]))
    ex_te = port_te - idx_te
    sr_te = ex_te.mean(1) / ex_te.std(1, ddof=1)
    info = {
        "n_candidates": len(sr), "train_months": T,
        "best_candidate": labels[best],
        "best_train_information_ratio": float(sr[best] * np.sqrt(12)),
        "best_test_information_ratio": float(sr_te[best] * np.sqrt(12)),
        "expected_max_information_ratio_unskilled": float(sr0 * np.sqrt(12)),
        "deflated_sharpe_ratio": dsr,
        "pbo": pbo.pbo, "pbo_blocks": pbo.n_blocks, "pbo_splits": len(pbo.logits),
        "median_oos_sharpe_of_is_best": float(np.median(pbo.oos_sharpe_of_best) * np.sqrt(12)),
        "train_spa": spa,
        "rank_correlation_train_test_ir": float(pd.Series(sr).corr(pd.Series(sr_te),
                                                                     method="spearman")),
        "fitted_models_excluded_from_candidates": fitted,
        "fitted_models_information_ratio": {
            m: {"train": float(sr_all_tr[n_grid + i] * np.sqrt(12)),
                "test": float(sr_all_te[n_grid + i] * np.sqrt(12))}
            for i, m in enumerate(fitted)},
    }
    write_table(pd.DataFrame({"split": np.arange(len(pbo.logits)), "logit": pbo.logits,
                              "is_best": pbo.is_best, "oos_sharpe": pbo.oos_sharpe_of_best}),
                args.pbo, PBO_TABLE)
    write_json(info, args.info)
    log.info("DSR %.3f, PBO %.3f, SPA p %.3f", dsr, pbo.pbo, spa["spa_pvalue"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
