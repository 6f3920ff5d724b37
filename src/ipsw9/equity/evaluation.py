"""The chapter's evaluation steps on a :class:`~ipsw9.equity.panel.Design`, as the scripts of
``monitor_equity``, ``adaptive_equity`` and ``overfit_equity`` run them:

* :func:`monitor_run`: both change detectors on every factor, the monitor table and, on the
  generator's panel, the detection of its planted changes (:func:`planted_detection`);
* :func:`adaptive_comparison`: rolling-window model selection among the walk-forward streams
  and the factor-monitor model, against the static split (with Hansen SPA over the test months);
* :func:`overfitting_controls`: DSR, PBO by CSCV and SPA over a pre-specified grid of weightings
  searched in-sample (Genus' practice), the fitted models reported beside it.

Each returns a results object with ``summary_frame()``; the config sections are passed whole
(their defaults live in the schema only).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import kurtosis, skew

from ipsw9.equity.adaptive import (
    MonitorResult,
    detection_delays,
    factor_monitor,
    monitor_scores,
    rolling_selection,
)
from ipsw9.equity.backtest import index_returns, run_backtest, scores, top_quantile_weights
from ipsw9.equity.metrics import performance
from ipsw9.equity.overfit import deflated_sharpe_ratio, pbo_cscv, spa_tests
from ipsw9.equity.panel import Design
from ipsw9.equity.tables import split_rows

__all__ = ["AdaptiveComparison", "MonitorRun", "OverfitControls", "adaptive_comparison",
           "monitor_from_table", "monitor_run", "overfitting_controls", "planted_detection"]

#: The fitted network enters the overfitting table by its linearised weights, named so.
LINEARISED = {"nn": "nn_linearised"}


# --------------------------------------------------------------------------------------------
# Factor monitor
# --------------------------------------------------------------------------------------------

def planted_detection(mon: MonitorResult, names: list[str], meta: Mapping[str, Any],
                      t_crit: float, oos_delay: int) -> dict[str, Any]:
    """Delays of the generator's planted start/stop (months) and false alarms on its noise
    factors, beside the rolling-t rule (``|t| > t_crit``) and the out-of-sample delay."""
    on, off = names.index(meta["switch_on_factor"]), names.index(meta["switch_off_factor"])
    noise = [i for i, n in enumerate(names) if meta["roles"][n] == "noise"]
    r_on, r_off = meta["switch_on_row"], meta["switch_off_row"]
    after_on = np.flatnonzero(mon.ic_t[r_on:, on] > t_crit)
    after_off = np.flatnonzero(mon.ic_t[r_off:, off] < t_crit)
    n_months = mon.added.shape[0]
    return {
        "start_delay_months": detection_delays(mon, on, r_on, "start"),
        "stop_delay_months": detection_delays(mon, off, r_off, "stop"),
        "rolling_t_start_delay_months": int(after_on[0]) + 1 if after_on.size else None,
        "rolling_t_stop_delay_months": int(after_off[0]) + 1 if after_off.size else None,
        "out_of_sample_delay_months": oos_delay,
        "noise_false_alarms": int(mon.added[:, noise].sum()),
        "noise_false_alarms_per_100_factor_months": float(
            100 * mon.added[:, noise].sum() / (len(noise) * n_months)),
        "noise_factors_ever_added": int(mon.added[:, noise].any(0).sum()),
        "n_noise_factors": len(noise),
        "predictive_factors_added": [names[i] for i in range(len(names))
                                     if meta["roles"][names[i]] != "noise"
                                     and mon.added[:, i].any()],
    }


@dataclass
class MonitorRun:
    """``table``: factor_monitor.parquet (date x factor); ``info``: its JSON description."""

    table: pd.DataFrame
    info: dict[str, Any]

    def summary_frame(self) -> pd.DataFrame:
        """Per factor: number of adds and drops, and whether it is in the model at the end."""
        return pd.DataFrame({"adds": self.info["adds"], "drops": self.info["drops"]}).assign(
            active_at_end=lambda f: f.index.isin(self.info["active_at_end"]))


def monitor_run(d: Design, monitor: Mapping[str, Any], meta: Mapping[str, Any] | None
                ) -> MonitorRun:
    """Run CUSUM and Page-Hinkley on every factor; table of the configured ``detector``.

    ``monitor`` is the config section ``equity.monitor``; ``meta`` the generator's truth (or
    None on real data).
    """
    names = list(d.factor_names)
    results = {det: factor_monitor(d.X, d.R, d.valid, detector=det, shift=monitor["shift"],
                                   threshold=monitor["threshold"], window=monitor["window"])
               for det in ("cusum", "page_hinkley")}
    mon = results[monitor["detector"]]
    M, K = mon.ic.shape
    table = pd.DataFrame({
        "date": np.repeat(d.dates, K), "factor": np.tile(names, M),
        "ic": mon.ic.reshape(-1), "ic_mean": mon.ic_mean.reshape(-1),
        "ic_t": mon.ic_t.reshape(-1), "statistic": mon.stat.reshape(-1),
        "active": mon.active.reshape(-1), "added": mon.added.reshape(-1),
        "dropped": mon.dropped.reshape(-1), "sign": mon.sign.reshape(-1)})
    info: dict[str, Any] = {
        "detector": monitor["detector"], "shift": monitor["shift"],
        "threshold": monitor["threshold"], "window": monitor["window"],
        "adds": {n: int(c) for n, c in zip(names, mon.added.sum(0))},
        "drops": {n: int(c) for n, c in zip(names, mon.dropped.sum(0))},
        "active_at_end": [n for n, a in zip(names, mon.active[-1]) if a]}
    if meta is not None:
        info["planted"] = {det: planted_detection(r, names, meta, monitor["t_crit"],
                                                  monitor["oos_delay"])
                           for det, r in results.items()}
    return MonitorRun(table, info)


def monitor_from_table(df: pd.DataFrame, dates: np.ndarray, names: list[str]) -> MonitorResult:
    """Rebuild the (M, K) active/sign arrays of factor_monitor.parquet in design order."""
    piv = {c: df.pivot(index="date", columns="factor", values=c).reindex(
        index=pd.DatetimeIndex(dates), columns=names) for c in ("active", "sign")}
    z = np.zeros((len(dates), len(names)))
    return MonitorResult(ic=z, ic_mean=z, ic_t=z, stat=z,
                         active=piv["active"].to_numpy(dtype=bool), added=z.astype(bool),
                         dropped=z.astype(bool), sign=piv["sign"].to_numpy(dtype=float))


# --------------------------------------------------------------------------------------------
# Rolling model selection
# --------------------------------------------------------------------------------------------

@dataclass
class AdaptiveComparison:
    """``walk_forward`` (every stream), ``selection`` (rolling selection), ``metrics`` (test
    and common-period performance) and ``info`` (settings, selection counts, SPA)."""

    walk_forward: pd.DataFrame
    selection: pd.DataFrame
    metrics: pd.DataFrame
    info: dict[str, Any]

    def summary_frame(self) -> pd.DataFrame:
        """Test-period metrics, one row per strategy."""
        m = self.metrics[self.metrics["period"] == "test"]
        return m.pivot(index="model", columns="metric", values="value")


def adaptive_comparison(d: Design, streams: Mapping[str, np.ndarray], mon: MonitorResult, *,
                        split: Mapping[str, Any], strategy: Mapping[str, Any],
                        adaptive: Mapping[str, Any], overfit: Mapping[str, Any]
                        ) -> AdaptiveComparison:
    """Rolling selection among the walk-forward ``streams`` (``{name: (M,) portfolio returns,
    NaN before trading}``) and the factor-monitor model (equal weights on ``mon``'s active
    factors, from the same first month as the refitted models), scored on the static split's
    test months and on the months every strategy trades."""
    M = d.n_months
    _, te = split_rows(M, split["train_months"], split["test_months"])
    L = int(adaptive["window"])
    streams = dict(streams)
    res = run_backtest(monitor_scores(d.X, mon), d.R, d.valid, quantile=strategy["quantile"],
                       cost_bps=strategy["cost_bps"])
    mon_port = res.portfolio.copy()
    mon_port[:L] = np.nan  # same start as the refitted models: a fair comparison
    streams["factor_monitor"] = mon_port
    index = res.index

    names = list(streams)
    cand = np.vstack([streams[n] for n in names])
    choice, sel, tm = rolling_selection(cand, index, lookback=int(adaptive["selection_lookback"]),
                                        measure=adaptive["selection_measure"])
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
                    block_size=int(overfit["block_size"]), reps=int(overfit["spa_reps"]),
                    seed=int(overfit["seed"]))
    counts = selection["chosen"].value_counts()
    info = {"window": L, "refit_every": adaptive["refit_every"],
            "ga_generations": adaptive["ga_generations"],
            "nn_iterations": adaptive["nn_iterations"],
            "selection_lookback": adaptive["selection_lookback"],
            "selection_measure": adaptive["selection_measure"],
            "common_months": [str(d.dates[common][0])[:10], str(d.dates[-1])[:10]]
            if common.start < M else None,
            "selection_counts": {str(k): int(v) for k, v in counts.items()},
            "test_spa_vs_index": spa, "test_strategies": list(test_ret)}
    return AdaptiveComparison(pd.concat(wf_all, ignore_index=True), selection,
                              pd.DataFrame(rows), info)


# --------------------------------------------------------------------------------------------
# Overfitting controls
# --------------------------------------------------------------------------------------------

@dataclass
class OverfitControls:
    """``pbo``: the CSCV table (split, logit, is_best, oos_sharpe); ``info``: DSR, PBO, SPA."""

    pbo: pd.DataFrame
    info: dict[str, Any]

    def summary_frame(self) -> pd.DataFrame:
        """One row: DSR, PBO, SPA p-value, the in-sample best's train and test IR."""
        i = self.info
        return pd.DataFrame([{
            "deflated_sharpe_ratio": i["deflated_sharpe_ratio"], "pbo": i["pbo"],
            "spa_pvalue": i["train_spa"]["spa_pvalue"],
            "best_train_information_ratio": i["best_train_information_ratio"],
            "best_test_information_ratio": i["best_test_information_ratio"]}])


def overfitting_controls(d: Design, weights: pd.DataFrame, *, split: Mapping[str, Any],
                         strategy: Mapping[str, Any], overfit: Mapping[str, Any]
                         ) -> OverfitControls:
    """DSR, PBO and SPA of the in-sample best of ``overfit["n_candidates"]`` uniform random
    weightings in [-1, 1]^K; the fitted models (``weights``, weights.parquet) are scored beside
    the grid but not in it (fitted on all training months, they would be in-sample on both
    CSCV halves: PBO = 0 and DSR = 1 by construction)."""
    tr, te = split_rows(d.n_months, split["train_months"], split["test_months"])
    rng = np.random.default_rng(int(overfit["seed"]))
    K = len(d.factor_names)
    models = weights.pivot(index="model", columns="factor", values="weight")[
        list(d.factor_names)]
    fitted = [LINEARISED[m] if m in LINEARISED else m for m in models.index]
    n_grid = int(overfit["n_candidates"])
    grid = np.vstack([rng.uniform(-1, 1, (n_grid, K)), models.to_numpy()])
    labels = [f"grid_{i}" for i in range(n_grid)] + list(models.index)

    def excess(rows: slice) -> tuple[np.ndarray, np.ndarray]:
        part = d.slice(rows)
        w = top_quantile_weights(scores(part.X, grid), part.valid, strategy["quantile"])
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
    pbo = pbo_cscv(ex_tr.T, n_blocks=int(overfit["pbo_blocks"]))
    spa = spa_tests(idx_tr, port_tr.T, block_size=int(overfit["block_size"]),
                    reps=int(overfit["spa_reps"]), seed=int(overfit["seed"]))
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
    table = pd.DataFrame({"split": np.arange(len(pbo.logits)), "logit": pbo.logits,
                          "is_best": pbo.is_best, "oos_sharpe": pbo.oos_sharpe_of_best})
    return OverfitControls(table, info)
