"""Chapter 4's claims ledger (see :mod:`ipsw9.claims`), built from the chapter's outputs.

Reads the static backtest's monthly returns, the overfitting controls (DSR, PBO, SPA), the
monitor's detection summary, the panel's description (delistings) and, on synthetic data, the CUSUM calibration over fresh seeds
(:mod:`ipsw9.equity.calibration`).  Genus' sample data are not public, so the chapter's own
figures cannot be checked; on the seeded generator (planted premia) a "model beats the index"
verdict says only that the planted signal is found, so it is ``not_testable``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.claims import Claim, ledger, seeded_verdict
from ipsw9.equity.metrics import information_ratio_ci

__all__ = ["chapter_claims", "excess_over"]


def excess_over(returns: pd.DataFrame, model: str, benchmark: str, period: str = "test"
                ) -> np.ndarray:
    """Monthly ``portfolio(model) - portfolio(benchmark)`` over ``period`` (aligned by date)."""
    r = returns[returns["period"] == period].pivot(index="date", columns="model",
                                                   values="portfolio")
    return (r[model] - r[benchmark]).dropna().to_numpy(float)


def _ir(e: np.ndarray) -> tuple[float, float, float]:
    lo, hi = information_ratio_ci(e)
    return float(e.mean() / e.std(ddof=1) * np.sqrt(12)), float(lo), float(hi)


def chapter_claims(returns: pd.DataFrame, overfit: Mapping[str, Any],
                   monitor: Mapping[str, Any], calibration: Mapping[str, Any] | None,
                   panel_info: Mapping[str, Any], *, data: str, source: str) -> pd.DataFrame:
    """The ledger rows of chapter 4 (sections 4.2-4.5, Figures 4.4-4.5, further work).

    ``panel_info`` is ``prepare_equity``'s description of the panel (its source, size and
    number of delistings).
    """
    rows: list[Claim] = []
    models = [m for m in ("ga", "nn", "nnls") if m in set(returns["model"])]
    label = {"ga": "genetic optimisation", "nn": "neural network",
             "nnls": "constrained least squares"}  # nnls_rank has its own row below

    # ---- 4.4 / Figures 4.4-4.5: each model against the index over the test months
    for m in models:
        r = returns[(returns["model"] == m) & (returns["period"] == "test")]
        ir, lo, hi = _ir(r["excess"].to_numpy(float))
        ok = lo > 0
        rows.append(Claim(
            f"fig-4.4-{m}", "4.4",
            f"Figures 4.4-4.5: the {label[m]} model outperforms the index out of sample.",
            f"Information ratio of the monthly excess over the equal-weighted index in the "
            f"{len(r)} test months, 95 % interval {'above' if ok else 'not above'} 0.",
            seeded_verdict("reproduced" if ok else ("contradicted" if hi < 0 else "open"),
                           data), data, value=ir, ci_low=lo, ci_high=hi, n_trials=len(r)))

    # ---- 4.5: the fitted models compare well -- against equal weights of the same factors
    if "equal_weight" in set(returns["model"]):
        for m in models:
            e = excess_over(returns, m, "equal_weight")
            ir, lo, hi = _ir(e)
            beats = lo > 0
            rows.append(Claim(
                f"4.5-{m}-vs-equal-weight", "4.5",
                f"The {label[m]} weights improve on simply weighting the factors equally.",
                f"Information ratio of {m} minus equal-weight monthly returns over the "
                f"{e.size} test months: {ir:.2f}, 95 % interval [{lo:.2f}, {hi:.2f}] "
                f"{'excludes' if beats or hi < 0 else 'contains'} 0"
                + ("" if beats else ": it does not beat equal weights out of sample") + ".",
                seeded_verdict("reproduced" if beats else "contradicted", data),
                data, value=ir, ci_low=lo, ci_high=hi, n_trials=e.size))

    # ---- overfitting controls in plain words (section 4.2's worry)
    dsr, pbo = overfit["deflated_sharpe_ratio"], overfit["pbo"]
    spa = overfit["train_spa"]["spa_pvalue"]
    tr, te = overfit["best_train_information_ratio"], overfit["best_test_information_ratio"]
    n = overfit["n_candidates"]
    rows.append(Claim(
        "4.2-in-sample-search", "4.2",
        "Choosing the most attractive of many weightings in-sample risks over-fitting; the "
        "2-year out-of-sample test guards against it.",
        f"Over {n} grid weightings in the training months: SPA p = {spa:.3f} (some weighting "
        f"beats the index: there is signal), PBO = {pbo:.2f} (the in-sample best usually stays "
        f"in the top half within the training months), DSR = {dsr:.2f} (its Sharpe ratio is "
        f"{'not ' if dsr < 0.95 else ''}larger than the best of {n} unskilled tries would "
        f"give); its information ratio falls from {tr:.2f} in-sample to {te:.2f} out of "
        "sample. These answer different questions: real signal in the grid does not make the "
        "chosen weighting's in-sample IR trustworthy. Value: DSR.",
        "explained" if (dsr < 0.95 and te < tr) else seeded_verdict("reproduced", data),
        data, value=dsr, n_trials=int(n)))

    # ---- Genus' challenge: timely add/drop of factors without over-fitting (CUSUM)
    planted = monitor.get("planted", {}).get(monitor.get("detector", "cusum"))
    if calibration is not None and planted is not None:
        cfg, cal = calibration["configured"], calibration["calibrated"]
        rows.append(Claim(
            "4.2-cusum-tuned-on-draw", "4.2",
            f"The monitor (h = {cfg['threshold']:g}) adds new factors with few false alarms.",
            f"On the reported draw h = {cfg['threshold']:g} gives "
            f"{planted['noise_false_alarms']} false alarms; over {cfg['n_seeds']} fresh seeds "
            f"it gives {cfg['false_alarms_per_run']:.2f} per run: h was tuned on the draw it "
            "was reported on.",
            "explained" if cfg["false_alarms_per_run"] > planted["noise_false_alarms"]
            else "reproduced", data, value=cfg["false_alarms_per_run"],
            n_trials=int(cfg["n_seeds"])))
        faster = (cal["median_start_delay"] is not None
                  and cal["median_start_delay"] < monitor.get("planted", {}).get(
                      monitor.get("detector", "cusum"), {}).get("out_of_sample_delay_months",
                                                                24))
        rows.append(Claim(
            "4.2-cusum-calibrated", "4.2, 4.5",
            "Adaptive tools can decide in a timely fashion (faster than the 2-year "
            "out-of-sample delay) whether a factor should be added or removed.",
            f"h = {cal['threshold']:g} calibrated on separate seeds (target "
            f"{calibration['target_false_alarms']:g} false alarms per run); over "
            f"{cal['n_seeds']} fresh seeds: {cal['false_alarms_per_run']:.2f} false alarms per "
            f"run, planted start detected in {cal['start_detected']:.0%} (median delay "
            f"{_fmt(cal['median_start_delay'])} months), planted stop in "
            f"{cal['stop_detected']:.0%} (median {_fmt(cal['median_stop_delay'])} months). "
            "Holds for the generator's planted premium. Value: median start delay.",
            "conditional" if faster else "contradicted", data,
            value=cal["median_start_delay"], robustness=cal["start_detected"],
            n_trials=int(cal["n_seeds"])))
    else:
        rows.append(Claim(
            "4.2-cusum-calibrated", "4.2, 4.5",
            "Adaptive tools can decide in a timely fashion whether a factor should be added or "
            "removed.",
            "Real data have no planted factor changes: delays and false alarms cannot be "
            "measured.", "not_testable", data, n_trials=0))

    # ---- survivorship: the universe the backtest can hold
    n_del = int(panel_info["n_delisted"])
    survivors = panel_info["source"] == "sp500" and data == "real"
    rows.append(Claim(
        "4.3-universe", "4.3",
        "The backtest ranks and trades the universe of stocks month by month.",
        "A stock is holdable for a month only if it is listed when the portfolio is formed: "
        "its next-month return is observed, or it delists that month and is held to its last "
        f"return (at its last price). This panel ({source}, {panel_info['n_assets']} assets, "
        f"{panel_info['n_months']} months) has {n_del} delisting(s)"
        + ("; the S&P 500 file holds only the 200 stocks that survived to its end, so its "
           "results hold for a survivor universe and overstate what a real-time investor "
           "could earn." if survivors else
           ("; none leave the panel early, so the results hold for a universe without "
            "delistings." if n_del == 0 else ", each held to its last return.")),
        "conditional", data, value=float(n_del), n_trials=int(panel_info["n_assets"])))

    # ---- further work: the footnote's rank-based objective for the constrained least squares
    if {"nnls", "nnls_rank"} <= set(returns["model"]):
        e = excess_over(returns, "nnls_rank", "nnls")
        ir, lo, hi = _ir(e)
        ic = returns[returns["period"] == "test"].groupby("model")["ic"].mean()
        better = lo > 0
        rows.append(Claim(
            "4.5-alternative-objectives", "4.3.4 (footnote), 4.5",
            "Further work: other objectives for the constrained least squares, e.g. the "
            "ranking of the stock returns, could improve it.",
            "Constrained least squares on cross-sectional return ranks (w >= 0, the same "
            "constraints) against the chapter's squared-return objective, top quintile over "
            f"the {e.size} test months: information ratio of the monthly difference {ir:.2f}, "
            f"95 % interval [{lo:.2f}, {hi:.2f}] "
            + ("above 0: the rank objective is better" if better else
               "below 0: the rank objective is worse" if hi < 0 else
               "contains 0: no improvement shown")
            + f"; mean test Spearman IC {ic['nnls_rank']:.3f} vs {ic['nnls']:.3f}. "
            "Value: information ratio of the difference.",
            seeded_verdict("reproduced" if better else "contradicted", data), data,
            value=ir, ci_low=lo, ci_high=hi, n_trials=e.size))
    else:
        rows.append(Claim(
            "4.5-alternative-objectives", "4.3.4 (footnote), 4.5",
            "Further work: other objectives for the constrained least squares, e.g. the "
            "ranking of the stock returns, could improve it.",
            "The rank-based constrained least squares (nnls_rank) was not run.", "open", data,
            n_trials=0))
    return ledger(rows)


def _fmt(v: float | None) -> str:
    return "n/a" if v is None else f"{v:g}"
