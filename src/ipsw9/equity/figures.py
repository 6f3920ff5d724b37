"""Figures of chapter 4: Figures 4.1-4.5 of the proceedings and the adaptive-evaluation figures
4.6-4.8.  Each function takes the chapter's tables (and JSON descriptions) and returns a Figure;
nothing here fits a model."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.plotting import plt

__all__ = ["COLORS", "adaptive_figure", "metrics_figure", "monitor_figure", "monitored_factors",
           "pbo_figure", "returns_figure", "slices_figure", "weights_figure"]

FIG45 = ["hit_ratio", "information_ratio", "return_ratio", "annual_excess_return",
         "annual_return"]
LABEL45 = ["Hit ratio (share of months)", "Excess information ratio\n(95% CI)",
           "Information ratio (raw returns)", "Annual excess return (%)",
           "Annual return (%, geometric)"]
SCALE45 = [1.0, 1.0, 1.0, 100.0, 100.0]
#: One colour per model, used in every figure of the chapter.
COLORS = {"ga": "C0", "nn": "C1", "nnls": "C2", "nnls_rank": "C4", "equal_weight": "C7"}
_LABELS = {"ga": "genetic algorithm", "nn": "neural network",
           "nnls": "constrained least squares", "nnls_rank": "constrained LS on ranks",
           "equal_weight": "equal weights"}


def _color(model: str) -> str:
    return COLORS[model] if model in COLORS else "k"


def weights_figure(w: pd.DataFrame, model: str, title: str, tag: str) -> plt.Figure:
    """Bar chart of one model's factor weights (Figures 4.1, 4.3)."""
    sub = w[w["model"] == model]
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.bar(np.arange(len(sub)), sub["weight"], color=_color(model))
    ax.set_xticks(np.arange(len(sub)), sub["factor"], rotation=90, fontsize=6)
    ax.set_ylabel("weight $w_j$")
    ax.set_title(f"{title} ({tag} data)")
    return fig


def slices_figure(sl: pd.DataFrame, info: Mapping[str, Any], tag: str) -> plt.Figure:
    """Figure 4.2: the GA objective along each coordinate through its optimum w0."""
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


def returns_figure(ret: pd.DataFrame, tag: str) -> plt.Figure:
    """Figure 4.4: test-period monthly returns and excess returns of each model."""
    test = ret[ret["period"] == "test"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for m, g in test.groupby("model", sort=False):
        a1.plot(g["date"], 100 * g["portfolio"], label=m, color=_color(str(m)), lw=1)
        a2.plot(g["date"], 100 * g["excess"], label=m, color=_color(str(m)), lw=1)
    g = test[test["model"] == test["model"].iloc[0]]
    a1.plot(g["date"], 100 * g["index"], "k--", lw=1, label="index")
    a1.set_ylabel("monthly return (%)")
    a2.set_ylabel("excess over index (%)")
    a2.axhline(0, color="k", lw=0.5)
    a1.legend(fontsize=7, ncol=6)
    a1.set_title(f"Figure 4.4: test-period top-quintile portfolios of the ranking models "
                 f"({tag} data)", fontsize=9)
    return fig


def metrics_figure(met: pd.DataFrame, tag: str) -> plt.Figure:
    """Figure 4.5: test-period performance measures per model."""
    test = met[met["period"] == "test"]
    models = list(dict.fromkeys(test["model"]))
    fig, axes = plt.subplots(1, len(FIG45), figsize=(11, 2.6))

    def val(mo: str, m: str) -> float:
        return float(test[(test["model"] == mo) & (test["metric"] == m)]["value"].iloc[0])

    for ax, m, lab, sc in zip(axes, FIG45, LABEL45, SCALE45):
        vals = np.array([val(mo, m) for mo in models]) * sc
        ax.bar(np.arange(len(models)), vals, color=[_color(mo) for mo in models])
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


def monitored_factors(mon: pd.DataFrame, meta: Mapping[str, Any] | None,
                      n_strongest: int = 6) -> list[str]:
    """The factors Figure 4.6 shows: on synthetic data the planted predictive factors and one
    noise factor; otherwise the ``n_strongest`` by mean absolute IC."""
    if meta is not None:
        noise = [n for n, r in meta["roles"].items() if r == "noise"]
        return list(meta["predictive_factors"]) + noise[:1]
    strength = mon.groupby("factor")["ic"].mean().abs().sort_values(ascending=False,
                                                                     kind="stable")
    return [str(f) for f in strength.index[:n_strongest]]


def _spans(dates: pd.Series, flag: pd.Series) -> list[tuple[Any, Any]]:
    """(first, last) date of each run of True in ``flag``."""
    d, f = dates.to_numpy(), flag.to_numpy(dtype=bool)
    edges = np.diff(np.concatenate([[0], f.astype(int), [0]]))
    return [(d[a], d[b - 1]) for a, b in zip(np.flatnonzero(edges == 1),
                                             np.flatnonzero(edges == -1))]


def monitor_figure(mon: pd.DataFrame, minfo: Mapping[str, Any],
                   meta: Mapping[str, Any] | None, tag: str) -> plt.Figure:
    """Figure 4.6 (extension): factor monitoring as small multiples, one row per factor.

    Left: the rolling IC t-statistic with the +-2 band; right: the detector statistic with its
    decision interval h.  Shaded: months the factor is in the model; orange line: the planted
    start/stop (synthetic data).  Separate axes (no twin axes) and 9-10 pt text.
    """
    factors = monitored_factors(mon, meta)
    n = len(factors)
    fig, axes = plt.subplots(n, 2, figsize=(11, 1.9 * n + 0.8), sharex=True, squeeze=False)
    det = str(minfo["detector"])
    planted = {}
    if meta is not None:
        planted = {meta["switch_on_factor"]: ("planted start", meta["switch_on_date"]),
                   meta["switch_off_factor"]: ("planted stop", meta["switch_off_date"])}
    for i, f in enumerate(factors):
        g = mon[mon["factor"] == f].sort_values("date")
        role = f" ({meta['roles'][f]})" if meta is not None else ""
        a, b = axes[i]
        a.plot(g["date"], g["ic_t"], color="C0", lw=1.2)
        for y in (-2.0, 2.0):
            a.axhline(y, color="C0", ls=":", lw=0.9)
        b.plot(g["date"], g["statistic"], color="C3", lw=1.2)
        b.axhline(float(minfo["threshold"]), color="C3", ls="--", lw=0.9)
        for ax in (a, b):
            for lo, hi in _spans(g["date"], g["active"]):
                ax.axvspan(lo, hi, color="tab:green", alpha=0.15, lw=0)
            if f in planted:
                ax.axvline(pd.Timestamp(planted[f][1]), color="tab:orange", lw=2.2)
            ax.tick_params(labelsize=9)
        a.set_ylabel(f"{f}{role}", fontsize=10)
    axes[0, 0].set_title("rolling IC t-statistic (dotted: ±2)", fontsize=10)
    axes[0, 1].set_title(f"{det} statistic (dashed: h = {float(minfo['threshold']):g})",
                         fontsize=10)
    handles = [plt.Rectangle((0, 0), 1, 1, color="tab:green", alpha=0.3, label="in the model")]
    if planted:
        handles.append(plt.Line2D([], [], color="tab:orange", lw=2.2,
                                  label="planted start / stop"))
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=9, frameon=False)
    fig.suptitle(f"Figure 4.6 (extension): factor monitor, {n} factors ({tag} data)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    return fig


_FAMILIES = ("ga", "nn", "nnls", "equal_weight")


def adaptive_figure(wf: pd.DataFrame, ret: pd.DataFrame, tag: str) -> plt.Figure:
    """Figure 4.7 (extension): cumulative excess returns as small multiples.

    One panel per model (rolling-window refit solid, expanding dashed, the static split's
    test-period line dotted) and one panel for the adaptive strategies (factor monitor,
    rolling selection); the rolling selection is drawn faintly in every panel as a common
    reference, and the y axes are shared.
    """
    strategies = list(dict.fromkeys(wf["strategy"]))
    static = ret[ret["period"] == "test"]
    test0 = static["date"].min()
    fams = [f for f in _FAMILIES if any(s == f or s.startswith(f + "_") for s in strategies)]
    fams.append("adaptive")
    ncol = 3 if len(fams) > 4 else 2
    nrow = int(np.ceil(len(fams) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), sharex=True,
                             sharey=True, squeeze=False)

    def cum(g: pd.DataFrame) -> tuple[pd.Series, np.ndarray]:
        return g["date"], 100 * np.cumsum(g["excess"].to_numpy())

    sel = wf[wf["strategy"] == "rolling_selection"]
    for ax, fam in zip(axes.ravel(), fams):
        if len(sel) and fam != "adaptive":
            ax.plot(*cum(sel), color="0.6", lw=2.5, alpha=0.5, label="rolling selection")
        if fam == "adaptive":
            for s, style in (("rolling_selection", dict(color="k", lw=2.0)),
                             ("factor_monitor", dict(color="C3", lw=1.6))):
                g = wf[wf["strategy"] == s]
                if len(g):
                    ax.plot(*cum(g), label=s.replace("_", " "), **style)
            ax.set_title("adaptive strategies", fontsize=10)
        else:
            c = _color(fam)
            for s, ls, lab in ((f"{fam}_rolling", "-", "rolling refit"),
                               (f"{fam}_expanding", "--", "expanding refit"),
                               (fam, "-", "monthly refit")):
                g = wf[wf["strategy"] == s]
                if len(g):
                    ax.plot(*cum(g), color=c, ls=ls, lw=1.6, label=lab)
            models = [fam] + (["nnls_rank"] if fam == "nnls" else [])
            for m in models:
                g = static[static["model"] == m]
                if len(g):
                    ax.plot(*cum(g), color=_color(m), ls=":", lw=2.0,
                            label=f"static {m}" if len(models) > 1 else "static split")
            ax.set_title(_LABELS[fam], fontsize=10)
        if pd.notna(test0):
            ax.axvline(test0, color="k", lw=0.6, ls="-.")
        ax.axhline(0, color="k", lw=0.5)
        ax.tick_params(labelsize=9)
        ax.legend(fontsize=8, loc="upper left")
    for ax in axes.ravel()[len(fams):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("cumulative excess (%)", fontsize=9)
    for ax in axes.ravel():
        for lab in ax.get_xticklabels():
            lab.set_rotation(30)
    fig.suptitle("Figure 4.7 (extension): sums of monthly excess returns over the index; "
                 f"dash-dot line: start of the static test period ({tag} data)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return fig


def pbo_figure(pbo: pd.DataFrame, oinfo: Mapping[str, Any], tag: str) -> plt.Figure:
    """Figure 4.8 (extension): histogram of the CSCV logits."""
    fig, ax = plt.subplots(figsize=(5, 3))
    ax.hist(pbo["logit"], bins=40, color="C4")
    ax.axvline(0, color="k")
    ax.set_xlabel("logit of the in-sample best's out-of-sample relative rank")
    ax.set_ylabel("number of splits")
    ax.set_title(f"Figure 4.8 (extension): CSCV of {oinfo['n_candidates']} grid weightings, "
                 f"{oinfo['pbo_blocks']} blocks\nPBO = {oinfo['pbo']:.2f}, "
                 f"DSR = {oinfo['deflated_sharpe_ratio']:.2f} ({tag} data)", fontsize=8)
    return fig
