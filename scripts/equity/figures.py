"""Figures 4.1-4.5 of the proceedings and the adaptive-evaluation figures 4.6-4.8."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging
from ipsw9.io import read_table
from ipsw9.plotting import plt, save_figure

FIG45 = ["hit_ratio", "information_ratio", "return_ratio", "annual_excess_return",
         "annual_return"]
LABEL45 = ["Hit ratio (share of months)", "Excess information ratio\n(95% CI)",
           "Information ratio (raw returns)", "Annual excess return (%)",
           "Annual return (%, geometric)"]
SCALE45 = [1.0, 1.0, 1.0, 100.0, 100.0]
COLORS = {"ga": "C0", "nn": "C1", "nnls": "C2", "equal_weight": "C7"}


def weights_figure(w: pd.DataFrame, model: str, title: str, tag: str):
    sub = w[w["model"] == model]
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.bar(np.arange(len(sub)), sub["weight"], color=COLORS[model])
    ax.set_xticks(np.arange(len(sub)), sub["factor"], rotation=90, fontsize=6)
    ax.set_ylabel("weight $w_j$")
    ax.set_title(f"{title} ({tag} data)")
    return fig


def slices_figure(sl: pd.DataFrame, info: dict, tag: str):
    factors = list(dict.fromkeys(sl["factor"]))
    n = len(factors) + 1
    cols = int(np.ceil(np.sqrt(n)))
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(1.7 * cols, 1.5 * rows), sharey=True)
    fig.subplots_adjust(hspace=0.75, wspace=0.15)
    axes = np.atleast_1d(axes).reshape(-1)
    lo, hi = sl["weight"].min(), sl["weight"].max()
    f0 = 1200 * info["ga_objective_at_optimum"]
    axes[0].axhline(f0, color="k")
    axes[0].set_xlim(lo, hi)
    axes[0].set_title(f"limits [{lo:g}, {hi:g}]\nf(w0)={f0:.1f}%/yr", fontsize=6)
    for ax, f in zip(axes[1:], factors):
        s = sl[sl["factor"] == f]
        ax.plot(s["weight"], 1200 * s["objective"], lw=0.8)
        ax.axvline(s["optimum"].iloc[0], color="r", lw=0.6)
        ax.set_title(f, fontsize=6, pad=1)
        ax.tick_params(labelsize=5)
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle("Figure 4.2: training excess return (% per year) along each weight through the "
                 f"GA optimum w0, weight on the x axes ({tag} data)", fontsize=8)
    return fig


def returns_figure(ret: pd.DataFrame, tag: str):
    test = ret[ret["period"] == "test"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for m, g in test.groupby("model", sort=False):
        a1.plot(g["date"], 100 * g["portfolio"], label=m, color=COLORS.get(m), lw=1)
        a2.plot(g["date"], 100 * g["excess"], label=m, color=COLORS.get(m), lw=1)
    g = test[test["model"] == test["model"].iloc[0]]
    a1.plot(g["date"], 100 * g["index"], "k--", lw=1, label="index")
    a1.set_ylabel("monthly return (%)")
    a2.set_ylabel("excess over index (%)")
    a2.axhline(0, color="k", lw=0.5)
    a1.legend(fontsize=7, ncol=5)
    a1.set_title(f"Figure 4.4: test-period top-quintile portfolios of the ranking models "
                 f"({tag} data)", fontsize=9)
    return fig


def metrics_figure(met: pd.DataFrame, tag: str):
    test = met[met["period"] == "test"]
    models = list(dict.fromkeys(test["model"]))
    fig, axes = plt.subplots(1, len(FIG45), figsize=(11, 2.6))
    def val(mo: str, m: str) -> float:
        return float(test[(test["model"] == mo) & (test["metric"] == m)]["value"].iloc[0])

    for ax, m, lab, sc in zip(axes, FIG45, LABEL45, SCALE45):
        vals = np.array([val(mo, m) for mo in models]) * sc
        ax.bar(np.arange(len(models)), vals, color=[COLORS.get(mo) for mo in models])
        if m == "information_ratio":
            lo = np.array([val(mo, "information_ratio_low") for mo in models])
            hi = np.array([val(mo, "information_ratio_high") for mo in models])
            ax.errorbar(np.arange(len(models)), vals, yerr=[vals - lo, hi - vals], fmt="none",
                        ecolor="k", lw=0.8, capsize=2)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xticks(np.arange(len(models)), models, rotation=45, fontsize=6)
        ax.set_title(lab, fontsize=7)
    fig.subplots_adjust(wspace=0.45, top=0.8)
    fig.suptitle("Figure 4.5: test-period performance per model, top quintile vs the "
                 f"equal-weighted index ({tag} data)", fontsize=8, y=0.98)
    return fig


def monitor_figure(mon: pd.DataFrame, minfo: dict, meta: dict | None, tag: str):
    if meta is not None:
        factors = meta["predictive_factors"] + [n for n, r in meta["roles"].items()
                                                if r == "noise"][:1]
    else:
        strength = mon.groupby("factor")["ic"].mean().abs().sort_values(ascending=False)
        factors = list(strength.index[:6])
    fig, axes = plt.subplots(len(factors), 1, figsize=(8, 1.4 * len(factors)), sharex=True)
    for ax, f in zip(np.atleast_1d(axes), factors):
        g = mon[mon["factor"] == f]
        ax.plot(g["date"], g["ic_t"], color="C0", lw=0.8, label="rolling IC t")
        ax.axhline(2.0, color="C0", ls=":", lw=0.6)
        ax2 = ax.twinx()
        ax2.plot(g["date"], g["statistic"], color="C3", lw=0.8, label=minfo["detector"])
        ax2.axhline(minfo["threshold"], color="C3", ls=":", lw=0.6)
        ax2.grid(False)
        ax2.set_ylabel("detector", fontsize=6, color="C3")
        ax2.tick_params(labelsize=6)
        ax.tick_params(labelsize=6)
        for dte in g["date"][g["added"]]:
            ax.axvline(dte, color="g", lw=1.2)
        for dte in g["date"][g["dropped"]]:
            ax.axvline(dte, color="k", lw=1.2, ls="--")
        role = meta["roles"][f] if meta is not None else ""
        if meta is not None and f == meta["switch_on_factor"]:
            ax.axvline(pd.Timestamp(meta["switch_on_date"]), color="orange", lw=2, alpha=0.5)
        if meta is not None and f == meta["switch_off_factor"]:
            ax.axvline(pd.Timestamp(meta["switch_off_date"]), color="orange", lw=2, alpha=0.5)
        ax.set_ylabel(f"{f} {role}\nIC t-stat", fontsize=6)
    np.atleast_1d(axes)[0].set_title(
        f"Figure 4.6 (extension): rolling IC t-statistic (blue, left), {minfo['detector']} "
        f"statistic (red, right); green = add, black = drop, orange = planted change "
        f"({tag} data)", fontsize=7)
    return fig


def adaptive_figure(wf: pd.DataFrame, ret: pd.DataFrame, tag: str):
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.set_prop_cycle(color=plt.get_cmap("tab20").colors)
    for s, g in wf.groupby("strategy", sort=False):
        lw = 2.0 if s in ("rolling_selection", "factor_monitor") else 0.8
        ax.plot(g["date"], 100 * np.cumsum(g["excess"]), lw=lw, label=s)
    for m, g in ret[ret["period"] == "test"].groupby("model", sort=False):
        ax.plot(g["date"], 100 * np.cumsum(g["excess"]), "--", lw=0.8, label=f"{m} static")
    ax.set_ylabel("sum of monthly excess returns (%)")
    ax.legend(fontsize=6, ncol=4)
    ax.set_title(f"Figure 4.7 (extension): walk-forward refits, factor monitor and rolling "
                 f"selection vs the static split ({tag} data)", fontsize=8)
    return fig


def pbo_figure(pbo: pd.DataFrame, oinfo: dict, tag: str):
    fig, ax = plt.subplots(figsize=(5, 3))
    ax.hist(pbo["logit"], bins=40, color="C4")
    ax.axvline(0, color="k")
    ax.set_xlabel("logit of the in-sample best's out-of-sample relative rank")
    ax.set_ylabel("number of splits")
    ax.set_title(f"Figure 4.8 (extension): CSCV of {oinfo['n_candidates']} grid weightings, "
                 f"{oinfo['pbo_blocks']} blocks\nPBO = {oinfo['pbo']:.2f}, "
                 f"DSR = {oinfo['deflated_sharpe_ratio']:.2f} ({tag} data)", fontsize=8)
    return fig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    for a in ("weights", "returns", "metrics", "slices", "fit-info", "monitor", "monitor-info",
              "walk-forward", "pbo", "overfit-info", "panel-info", "outdir"):
        parser.add_argument(f"--{a}", required=True)
    parser.add_argument("--truth-meta", default=None)
    args = parser.parse_args(argv)
    configure_logging()

    def js(path: str) -> dict:
        with open(path) as fh:
            return json.load(fh)

    tag = "synthetic" if js(args.panel_info)["synthetic"] else "real"
    meta = js(args.truth_meta) if args.truth_meta else None
    w = read_table(args.weights)
    out = args.outdir
    save_figure(weights_figure(w, "ga", "Figure 4.1: factor weights from the genetic algorithm",
                               tag), f"{out}/fig_4_1.png")
    save_figure(slices_figure(read_table(args.slices), js(args.fit_info), tag),
                f"{out}/fig_4_2.png")
    save_figure(weights_figure(w, "nnls", "Figure 4.3: factor weights from non-negative least "
                               "squares", tag), f"{out}/fig_4_3.png")
    ret = read_table(args.returns)
    save_figure(returns_figure(ret, tag), f"{out}/fig_4_4.png")
    save_figure(metrics_figure(read_table(args.metrics), tag), f"{out}/fig_4_5.png")
    save_figure(monitor_figure(read_table(args.monitor), js(args.monitor_info), meta, tag),
                f"{out}/fig_4_6.png")
    save_figure(adaptive_figure(read_table(args.walk_forward), ret, tag), f"{out}/fig_4_7.png")
    save_figure(pbo_figure(read_table(args.pbo), js(args.overfit_info), tag),
                f"{out}/fig_4_8.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
