"""Rolling-window model selection among the walk-forward models and the factor-monitor model,
compared with the static 113/36 split; Hansen SPA / White reality check over the test months."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.adaptive import MonitorResult, monitor_scores, rolling_selection
from ipsw9.equity.backtest import run_backtest
from ipsw9.equity.metrics import performance
from ipsw9.equity.overfit import spa_tests
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import (
    FACTOR_MONITOR,
    METRICS_TABLE,
    ROLLING_SELECTION,
    WALK_FORWARD,
    split_rows,
)
from ipsw9.io import read_table, write_json, write_table


def monitor_from_table(df: pd.DataFrame, dates: np.ndarray, names: list[str]) -> MonitorResult:
    """Rebuild the (M, K) active/sign arrays of factor_monitor.parquet in design order."""
    piv = {c: df.pivot(index="date", columns="factor", values=c).reindex(
        index=pd.DatetimeIndex(dates), columns=names) for c in ("active", "sign")}
    z = np.zeros((len(dates), len(names)))
    return MonitorResult(ic=z, ic_mean=z, ic_t=z, stat=z,
                         active=piv["active"].to_numpy(dtype=bool), added=z.astype(bool),
                         dropped=z.astype(bool), sign=piv["sign"].to_numpy(dtype=float))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--panel", required=True)
    parser.add_argument("--monitor", required=True, help="factor_monitor.parquet")
    parser.add_argument("--streams", nargs="+", required=True,
                        help="walk_forward/<model>.parquet of each model")
    parser.add_argument("--walk-forward", required=True, help="all streams (Parquet)")
    parser.add_argument("--selection", required=True)
    parser.add_argument("--metrics", required=True)
    parser.add_argument("--info", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    ap, st = p["adaptive"], p["strategy"]
    d = design(load_panel(args.panel), winsor=p["winsor"])
    M = d.n_months
    _, te = split_rows(M, p["split"]["train_months"], p["split"]["test_months"])
    L = int(ap["window"])
    dates = pd.DatetimeIndex(d.dates)

    streams: dict[str, np.ndarray] = {}
    for path in args.streams:
        wf = read_table(path, WALK_FORWARD)
        for name, g in wf.groupby("strategy", sort=False):
            r = pd.Series(g["portfolio"].to_numpy(), index=pd.DatetimeIndex(g["date"]))
            streams[str(name)] = r.reindex(dates).to_numpy()
    mon = monitor_from_table(read_table(args.monitor, FACTOR_MONITOR), d.dates,
                             list(d.factor_names))
    res = run_backtest(monitor_scores(d.X, mon), d.R, d.valid, quantile=st["quantile"],
                       cost_bps=st["cost_bps"])
    mon_port = res.portfolio.copy()
    mon_port[:L] = np.nan  # same start as the refitted models: a fair comparison
    streams["factor_monitor"] = mon_port
    index = res.index

    names = list(streams)
    cand = np.vstack([streams[n] for n in names])
    choice, sel, tm = rolling_selection(cand, index, lookback=int(ap["selection_lookback"]),
                                        measure=ap["selection_measure"])
    ok = choice >= 0
    period = np.where(np.arange(M) >= te.start, "test", "train")
    selection = pd.DataFrame({
        "date": d.dates[ok], "chosen": np.array(names, dtype=object)[choice[ok]],
        "portfolio": sel[ok], "index": index[ok], "excess": sel[ok] - index[ok],
        "trailing_measure": tm[choice[ok], np.flatnonzero(ok)], "period": period[ok]})
    streams["rolling_selection"] = sel

    wf_all = [pd.DataFrame({"strategy": n, "date": d.dates[np.isfinite(r)],
                            "portfolio": r[np.isfinite(r)], "index": index[np.isfinite(r)],
                            "excess": (r - index)[np.isfinite(r)]}) for n, r in streams.items()]
    rows = []
    first_sel = int(np.flatnonzero(ok)[0]) if ok.any() else M
    common = slice(max(L, first_sel), M)  # months where every strategy trades
    test_ret = {}
    for n, r in streams.items():
        for per, sl in (("test", te), ("walk_forward", common)):
            seg = r[sl]
            if np.isfinite(seg).all() and len(seg) >= 2:
                perf = performance(seg, index[sl])
                rows += [{"model": n, "metric": k, "value": v, "period": per}
                         for k, v in perf.items()]
                if per == "test":
                    test_ret[n] = seg
    spa = spa_tests(index[te], np.column_stack(list(test_ret.values())),
                    block_size=int(p["overfit"]["block_size"]), reps=int(p["overfit"]["spa_reps"]),
                    seed=int(p["overfit"]["seed"]))
    counts = selection["chosen"].value_counts()
    info = {"window": L, "refit_every": ap["refit_every"], "ga_generations": ap["ga_generations"],
            "nn_iterations": ap["nn_iterations"],
            "selection_lookback": ap["selection_lookback"],
            "selection_measure": ap["selection_measure"],
            "common_months": [str(d.dates[common][0])[:10], str(d.dates[-1])[:10]]
            if common.start < M else None,
            "selection_counts": {str(k): int(v) for k, v in counts.items()},
            "test_spa_vs_index": spa, "test_strategies": list(test_ret)}
    write_table(pd.concat(wf_all, ignore_index=True), args.walk_forward, WALK_FORWARD)
    write_table(selection, args.selection, ROLLING_SELECTION)
    write_table(pd.DataFrame(rows), args.metrics, METRICS_TABLE)
    write_json(info, args.info)
    log.info("selection counts: %s", info["selection_counts"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
