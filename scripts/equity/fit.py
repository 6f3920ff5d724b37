"""Static 113/36 split of chapter 4: fit ga, nn, nnls, equal_weight; backtest; slices of the GA
objective (Figure 4.2)."""

from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.backtest import run_backtest, top_quantile_excess
from ipsw9.equity.metrics import performance
from ipsw9.equity.models import MODELS, make_model
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import METRICS_TABLE, RETURNS, SLICES, WEIGHTS, split_rows
from ipsw9.io import write_json, write_table


def metric_rows(model: str, period: str, res) -> list[dict]:
    perf = performance(res.portfolio, res.index, spread=res.spread, ic=res.ic,
                       turnover=res.turnover)
    return [{"model": model, "metric": k, "value": v, "period": period} for k, v in perf.items()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--panel", required=True)
    parser.add_argument("--weights", required=True)
    parser.add_argument("--returns", required=True)
    parser.add_argument("--metrics", required=True)
    parser.add_argument("--band-metrics", required=True)
    parser.add_argument("--slices", required=True)
    parser.add_argument("--fit-info", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    d = design(load_panel(args.panel), winsor=p["winsor"])
    tr, te = split_rows(d.n_months, p["split"]["train_months"], p["split"]["test_months"])
    train = d.slice(tr)
    st = p["strategy"]
    weights, returns, metrics, band, info = [], [], [], [], {"models": {}}
    fitted = {}
    for name in MODELS:
        t0 = time.perf_counter()
        model = make_model(name, p["models"].get(name)).fit(train.X, train.R, train.valid)
        secs = time.perf_counter() - t0
        fitted[name] = model
        weights += [{"model": name, "factor": f, "weight": w}
                    for f, w in zip(d.factor_names, model.weights_)]
        entry: dict = {"fit_seconds": secs}
        for period, rows in (("train", tr), ("test", te)):
            part = d.slice(rows)
            S = model.predict(part.X)
            res = run_backtest(S, part.R, part.valid, strategy="top_quantile",
                               quantile=st["quantile"], cost_bps=st["cost_bps"])
            metrics += metric_rows(name, period, res)
            returns.append(pd.DataFrame({
                "model": name, "date": part.dates, "period": period,
                "portfolio": res.portfolio, "index": res.index, "excess": res.excess,
                "turnover": res.turnover, "spread": res.spread, "ic": res.ic}))
            bres = run_backtest(S, part.R, part.valid, strategy="band", quantile=st["quantile"],
                                sell_below=st["sell_below"], cost_bps=st["cost_bps"])
            band += metric_rows(name, period, bres)
        if name == "ga":
            entry.update(fitness=model.fitness_, history=model.history_[::10].tolist())
        if name == "nn":
            entry.update(inputs=[d.factor_names[i] for i in model.inputs_],
                         input_correlations=model.input_correlations_.tolist(),
                         final_loss=float(model.loss_history_[-1]))
        if name == "nnls":
            entry.update(residual_norm=float(model.residual_norm_))
        info["models"][name] = entry
        log.info("%s fitted in %.2f s", name, secs)

    # Figure 4.2: the GA objective along each coordinate direction through its optimum w0.
    ga = fitted["ga"]
    lo, hi = p["models"]["ga"].get("bounds", [-1.0, 1.0])
    grid = np.linspace(lo, hi, int(p["slice_points"]))
    K, P = len(ga.weights_), len(grid)
    W = np.tile(ga.weights_, (K * P, 1))
    W[np.arange(K * P), np.repeat(np.arange(K), P)] = np.tile(grid, K)
    obj = top_quantile_excess(train.X, train.R, train.valid, W, st["quantile"])
    slices = pd.DataFrame({"factor": np.repeat(d.factor_names, P), "weight": np.tile(grid, K),
                           "objective": obj, "optimum": np.repeat(ga.weights_, P)})
    info["ga_objective_at_optimum"] = float(
        top_quantile_excess(train.X, train.R, train.valid, ga.weights_[None],
                            st["quantile"])[0])
    info["slice_max_objective"] = float(obj.max())
    info["train_dates"] = [str(train.dates[0])[:10], str(train.dates[-1])[:10]]
    info["test_dates"] = [str(d.dates[te][0])[:10], str(d.dates[te][-1])[:10]]

    write_table(pd.DataFrame(weights), args.weights, WEIGHTS)
    write_table(pd.concat(returns, ignore_index=True), args.returns, RETURNS)
    write_table(pd.DataFrame(metrics), args.metrics, METRICS_TABLE)
    write_table(pd.DataFrame(band), args.band_metrics, METRICS_TABLE)
    write_table(slices, args.slices, SLICES)
    write_json(info, args.fit_info)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
