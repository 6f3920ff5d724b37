"""Figures of the reservoir chapter (Figures 5.5-5.9, 5.11-5.16 of the proceedings, extended)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.ticker import MaxNLocator

from ipsw9.provenance import data_kind
from ipsw9.reservoir.tables import METHODS, PUBLISHED_MEAN_CORRELATION

__all__ = ["attribute_scatter", "best_worst_logs", "correlation_by_well", "local_layer_figure",
           "local_layer_figure_from_tables", "local_layer_log", "validation_curve"]

_COLORS = dict(zip(METHODS, plt.get_cmap("tab10").colors))


def _tag(synthetic: bool) -> str:
    return data_kind(synthetic, "data")


# Units of the targets and attributes the chapter's inputs use (unknown names: no unit).
_UNITS = {"velocity": "m/s", "vp": "m/s", "vs": "m/s", "bg_vel": "m/s", "rhob": "g/cm³",
          "impedance": "g/cm³·m/s", "inst_frequency": "Hz", "cos_inst_phase": "-"}


def _label(name: str) -> str:
    """Axis label with the unit where it is known: ``velocity (m/s)``."""
    unit = _UNITS.get(name)
    return f"{name} ({unit})" if unit else name


def attribute_scatter(table: pd.DataFrame, features: Sequence[str], target: str,
                      synthetic: bool) -> plt.Figure:
    """Target against each attribute with Pearson r over all wells (Figure 5.9)."""
    n = len(features)
    ncol = min(4, n)
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.0 * ncol, 2.6 * nrow), squeeze=False)
    y = table["target"].to_numpy(float)
    for ax, f in zip(axes.ravel(), features):
        x = table[f].to_numpy(float)
        r = np.corrcoef(x, y)[0, 1]
        ax.scatter(x, y, s=3, alpha=0.4, color="k")
        ax.set_title(f"{f}  (r = {r:.2f})")
        ax.set_xlabel(_label(f))
        ax.set_ylabel(_label(target))
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.suptitle(f"Target vs attributes (cf. Figure 5.9), {_tag(synthetic)}")
    fig.tight_layout()
    return fig


def best_worst_logs(predictions: pd.DataFrame, scores: pd.DataFrame, target: str,
                    synthetic: bool, protocol: str = "nested") -> plt.Figure:
    """True (red) and predicted (blue) logs of each method's best and worst well (Figs 5.5-5.8,
    5.11-5.13), leave-one-well-out predictions under ``protocol``."""
    methods = [m for m in METHODS if m in set(scores["method"])]
    fig, axes = plt.subplots(len(methods), 2, figsize=(9, 1.9 * len(methods)), squeeze=False)
    for i, m in enumerate(methods):
        sc = scores[(scores["method"] == m) & (scores["protocol"] == protocol)]
        sc = sc[np.isfinite(sc["correlation"])].sort_values("correlation")
        pr = predictions[(predictions["method"] == m) & (predictions["protocol"] == protocol)]
        for j, (label, row) in enumerate((("best", sc.iloc[-1]), ("worst", sc.iloc[0]))):
            ax = axes[i, j]
            g = pr[pr["well"] == row["well"]].sort_values("time_ms")
            ax.plot(g["time_ms"], g["true"], color="tab:red", lw=0.9, label="true")
            ax.plot(g["time_ms"], g["predicted"], color="tab:blue", lw=1.1, label="predicted")
            ax.set_title(f"{m}: {label} well {row['well']}, r = {row['correlation']:.2f}",
                         fontsize=8)
            ax.set_ylabel(_label(target), fontsize=8)
            if i == len(methods) - 1:
                ax.set_xlabel("two-way time (ms)")
    axes[0, 0].legend(loc="best", fontsize=7)
    fig.suptitle(f"Leave-one-well-out logs, {protocol} tuning, {_tag(synthetic)}")
    fig.tight_layout()
    return fig


def correlation_by_well(scores: pd.DataFrame, synthetic: bool) -> plt.Figure:
    """Per-well LOWO correlation of every method (nested), and the mean of each protocol beside
    the chapter's published averages (MLR 0.5857, GAM 0.5860, GRNN 0.633, spline 0.631), which
    come from other data (the workshop's 12 wells)."""
    methods = [m for m in METHODS if m in set(scores["method"])]
    nested = scores[scores["protocol"] == "nested"]
    wells = sorted(nested["well"].unique())
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [2, 1]})
    width = 0.8 / len(methods)
    for i, m in enumerate(methods):
        s = nested[nested["method"] == m].set_index("well").reindex(wells)
        ax.bar(np.arange(len(wells)) + (i - (len(methods) - 1) / 2) * width, s["correlation"],
               width, color=_COLORS[m], label=m)
    ax.set_xticks(np.arange(len(wells)), wells, rotation=60, fontsize=7)
    ax.set_ylabel("correlation (held-out well)")
    ax.set_xlabel("held-out well")
    ax.set_title("Per-well correlation, nested leave-one-well-out")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylim(top=1.15)  # headroom so the legend does not cover the bars
    ax.legend(fontsize=7, ncol=len(methods), loc="upper center")
    means = scores.groupby(["method", "protocol"])["correlation"].mean().unstack()
    x = np.arange(len(methods))
    bx.bar(x - 0.27, [means.loc[m, "nested"] for m in methods], 0.27, label="ours, nested",
           color="tab:blue")
    bx.bar(x, [means.loc[m, "chapter"] for m in methods], 0.27,
           label="ours, chapter's protocol", color="tab:orange")
    pub = [PUBLISHED_MEAN_CORRELATION.get(m, np.nan) for m in methods]
    bx.bar(x + 0.27, pub, 0.27, color="lightgrey", hatch="//", edgecolor="k",
           label="proceedings (other data)")
    for xi, m in zip(x, methods):
        txt = f"{means.loc[m, 'nested']:.3f}\n{means.loc[m, 'chapter']:.3f}"
        if m in PUBLISHED_MEAN_CORRELATION:
            txt += f"\n({PUBLISHED_MEAN_CORRELATION[m]:.4g})"
        bx.text(xi, 0.02, txt, ha="center", va="bottom", fontsize=6,
                bbox={"facecolor": "white", "alpha": 0.85, "linewidth": 0, "pad": 1})
    bx.set_xticks(x, methods, rotation=45, fontsize=7)
    bx.set_ylabel("mean per-well correlation")
    bx.set_title("Means: ours vs proceedings (other data)")
    bx.set_ylim(top=1.15)
    bx.legend(fontsize=6, loc="upper center", ncol=2)
    fig.suptitle(f"Leave-one-well-out correlation by method, {_tag(synthetic)}")
    fig.tight_layout()
    return fig


def validation_curve(curves: Mapping[str, Mapping[str, Any]], features: Sequence[str],
                     target_std: float, synthetic: bool) -> plt.Figure:
    """EMERGE's training and validation (LOWO) rms error against the number of attributes.

    ``curves``: ``{label: {"order": [...], "training_error": [...], "validation_error": [...]}}``
    (errors in target units; plotted in units of the target's standard deviation).
    """
    fig, ax = plt.subplots(figsize=(7, 4))
    for (label, c), col in zip(curves.items(), ("tab:blue", "tab:green", "tab:purple")):
        k = np.arange(1, len(c["training_error"]) + 1)
        ax.plot(k, np.asarray(c["training_error"]) / target_std, "--", color=col,
                label=f"training, {label}")
        v = np.asarray(c["validation_error"]) / target_std
        ax.plot(k, v, "-o", color=col, ms=4, label=f"validation (LOWO), {label}")
        best = int(np.argmin(v))
        ax.plot(k[best], v[best], "*", color="k", ms=11)
        names = " > ".join(c["order"])
        ax.text(0.01, 0.02 + 0.06 * list(curves).index(label), f"{label}: {names}",
                transform=ax.transAxes, fontsize=6)
    ax.set_xlabel("number of attributes (stepwise order)")
    ax.set_ylabel("rms error / σ(target)")
    ax.set_title(f"Stepwise attribute selection: validation-error curve, {_tag(synthetic)}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def local_layer_figure(wells_xy: pd.DataFrame, held_out: str, grid_x: np.ndarray,
                       grid_y: np.ndarray, surface: np.ndarray, layer_values: pd.DataFrame,
                       time_ms: float, target: str, synthetic: bool) -> plt.Figure:
    """Well map with the held-out well in blue (Figure 5.14) and the spline fit of the target
    in the depth plane at ``time_ms`` from the other wells (Figure 5.15)."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.6))
    other = wells_xy[wells_xy["well"] != held_out]
    ho = wells_xy[wells_xy["well"] == held_out]
    ax.scatter(other["x_m"], other["y_m"], color="tab:red", s=30, label="training wells")
    ax.scatter(ho["x_m"], ho["y_m"], color="tab:blue", s=60, label=f"predicted well {held_out}")
    for _, r in wells_xy.iterrows():
        ax.annotate(r["well"], (r["x_m"], r["y_m"]), fontsize=7, xytext=(3, 3),
                    textcoords="offset points")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Wells in the time plane (cf. Figure 5.14)")
    ax.legend(fontsize=7)
    # One colour scale for the surface and the wells' values: the grid can miss the cusps of
    # r^alpha (alpha < 1) at the wells, so a well's exact value may lie outside the surface's
    # gridded range; widening the levels keeps it from being clipped to the end colour.
    vals = layer_values["value"].to_numpy(float)
    lo = float(min(np.nanmin(surface), np.nanmin(vals) if vals.size else np.inf))
    hi = float(max(np.nanmax(surface), np.nanmax(vals) if vals.size else -np.inf))
    cs = bx.contourf(grid_x, grid_y, surface, levels=MaxNLocator(20).tick_values(lo, hi),
                     cmap="viridis")
    fig.colorbar(cs, ax=bx, label=_label(target))
    bx.scatter(layer_values["x_m"], layer_values["y_m"], c=layer_values["value"],
               cmap="viridis", norm=cs.norm, edgecolor="k", s=40)
    bx.scatter(ho["x_m"], ho["y_m"], marker="x", color="tab:blue", s=70)
    bx.set_aspect("equal")
    bx.set_xlabel("x (m)")
    bx.set_ylabel("y (m)")
    bx.set_title(f"Spline fit in the plane t = {time_ms:.0f} ms (cf. Figure 5.15)")
    fig.suptitle(f"Local depth-layer estimator, {_tag(synthetic)}")
    fig.tight_layout()
    return fig


def local_layer_figure_from_tables(wells: pd.DataFrame, grid: pd.DataFrame,
                                   layer_values: pd.DataFrame, held_out: str, time_ms: float,
                                   target: str, synthetic: bool) -> plt.Figure:
    """:func:`local_layer_figure` from the tables of ``local_plane_reservoir``: ``wells``
    (``well, x_m, y_m``), the long ``grid`` (``x_m, y_m, value``) and the layer values."""
    gx = np.unique(grid["x_m"].to_numpy(float))
    gy = np.unique(grid["y_m"].to_numpy(float))
    surface = grid.sort_values(["y_m", "x_m"])["value"].to_numpy(float).reshape(gy.size, gx.size)
    return local_layer_figure(wells[["well", "x_m", "y_m"]], held_out, gx, gy, surface,
                              layer_values, time_ms, target, synthetic)


def local_layer_log(pred: pd.DataFrame, well: str, r: float, target: str,
                    synthetic: bool) -> plt.Figure:
    """True (red) and local-estimator (blue) log of one held-out well (Figure 5.16)."""
    fig, ax = plt.subplots(figsize=(8, 3))
    g = pred[pred["well"] == well].sort_values("time_ms")
    ax.plot(g["time_ms"], g["true"], color="tab:red", lw=0.9, label="true")
    ax.plot(g["time_ms"], g["predicted"], color="tab:blue", lw=1.1, label="local estimate")
    ax.set_xlabel("two-way time (ms)")
    ax.set_ylabel(_label(target))
    ax.set_title(f"Local depth-layer estimator, well {well}, r = {r:.2f} (cf. Figure 5.16), "
                 f"{_tag(synthetic)}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
