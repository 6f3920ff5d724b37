"""Figures of chapter 1: Figures 1.4 and 1.5, tail mode shapes, frequency ratios, the driven
tail and the real limb data.  Each function takes the tables the compute steps wrote and returns
a :class:`matplotlib.figure.Figure`; none refits a model."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter

from ipsw9.dinosaurs.limbs import PUBLISHED_SLOPE
from ipsw9.plotting import plt

__all__ = ["fig_1_4", "fig_1_5", "fig_limb_scaling", "fig_modes", "fig_ratio",
           "fig_simulation"]

COLOURS = {"biped": "tab:red", "quadruped": "tab:blue"}


def _colour(g: str) -> str:
    return COLOURS.get(g, "tab:gray")


def _plain_log_ticks(ax: Axes, axes: str = "xy") -> None:
    """Plain decimal tick labels on log axes (0.3, 0.5, 1, 2, 5), not overlapping 3x10^-1."""

    def major(v, _pos):
        return f"{v:g}"

    def minor(v, _pos):
        mant = v / 10 ** np.floor(np.log10(v) + 1e-9)
        return f"{v:g}" if np.any(np.isclose(mant, (2.0, 3.0, 5.0))) else ""

    for name in axes:
        axis = ax.xaxis if name == "x" else ax.yaxis
        axis.set_major_formatter(FuncFormatter(major))
        axis.set_minor_formatter(FuncFormatter(minor))


def fig_1_4(table: pd.DataFrame, scaling: pd.DataFrame, bands: pd.DataFrame, label: str
            ) -> Figure:
    """Proceedings Figure 1.4: tail on leg length per group, the OLS and SMA lines of the
    scaling step (``scaling``: slopes with t / exact intervals; ``bands``: the lines and the
    SMA's pointwise band, from :func:`ipsw9.dinosaurs.lines.line_bands`), nothing refitted."""
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    slopes = scaling[(scaling["parameter"] == "slope")
                     & scaling["ci_method"].isin(["t", "exact"])].set_index(["group", "fit"])
    for g, sub in table.groupby("group", sort=True):
        ax.scatter(sub["leg_length_m"], sub["tail_length_m"], s=14, color=_colour(g),
                   label=f"{g} (n = {len(sub)})")
        for method, ls in (("sma", "-"), ("ols", "--")):
            fit = f"{method}_tail_on_leg"
            b = bands[(bands["group"] == g) & (bands["fit"] == fit)]
            sl = slopes.loc[(g, fit)]
            ax.plot(10 ** b["log10_x"], 10 ** b["log10_y"], ls, color=_colour(g), lw=1.2,
                    label=f"{g} {method.upper()} slope {sl['estimate']:.2f} "
                          f"[{sl['ci_low']:.2f}, {sl['ci_high']:.2f}]")
            if method == "sma":
                ax.fill_between(10 ** b["log10_x"], 10 ** b["log10_y_low"],
                                10 ** b["log10_y_high"], color=_colour(g), alpha=0.15, lw=0)
    ax.set(xscale="log", yscale="log", xlabel="leg length $L_{leg}$ (m)",
           ylabel="tail length $L_{tail}$ (m)",
           title=f"Proceedings Figure 1.4: tail against leg ({label} data)")
    _plain_log_ticks(ax)
    ax.legend(fontsize=6.5, loc="upper left")
    return fig


def fig_1_5(inv: pd.DataFrame, label: str) -> Figure:
    """Proceedings Figure 1.5: the invariant (1.1) against the optimal (1.2), per taxon."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), sharey=True)
    cols = (("log10_invariant_1_1", "beam/pendulum (1.1): $L_{tail}^4/(L_{leg}R_{tail}^2)$"),
            ("log10_optimal_1_2", "variance-minimising (1.2): $L_{tail}^aR_{tail}^b/L_{leg}$"))
    for ax, (col, title) in zip(axes, cols):
        for g, sub in inv.groupby("group", sort=True):
            z = sub[col].to_numpy()
            ax.scatter(sub["leg_length_m"], z - z.mean(), s=14, color=_colour(g),
                       label=f"{g}: SD {np.std(z, ddof=1):.3f} dex")
        ax.axhline(0, color="k", lw=0.6)
        ax.set(xscale="log", xlabel="leg length $L_{leg}$ (m)", title=title)
        _plain_log_ticks(ax, "x")
        ax.title.set_fontsize(8)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("log10 of the expression minus its group mean")
    fig.suptitle(f"Proceedings Figure 1.5: the invariant of (1.1) against the optimal expression "
                 f"({label} data)", fontsize=9)
    return fig


def fig_modes(shapes: pd.DataFrame, modes: pd.DataFrame, label: str) -> Figure:
    """Natural modes of the block model (1.11) of one taxon per group, with frequencies."""
    groups = sorted(shapes["group"].unique())
    fig, axes = plt.subplots(1, len(groups), figsize=(4.5 * len(groups), 3.6), squeeze=False)
    for ax, g in zip(axes[0], groups):
        sub = shapes[shapes["group"] == g]
        taxon = sub["taxon"].iloc[0]
        for k, part in sub.groupby("mode"):
            f = modes[(modes["taxon"] == taxon) & (modes["mode"] == k)]["frequency_hz"].iloc[0]
            ax.plot(np.r_[0, part["s_over_length"]], np.r_[0, part["deflection"]],
                    label=f"mode {k}: {f:.3g} Hz")
        ax.axhline(0, color="k", lw=0.5)
        ax.set(xlabel="position along the tail s / L", ylabel="lateral deflection (max 1)",
               title=f"{g}: {taxon}")
        ax.legend(fontsize=7)
    n_blocks = shapes.groupby(["taxon", "mode"]).size().max()
    fig.suptitle(f"Natural modes of the block model (1.11), {n_blocks} blocks, tapered tail, "
                 f"clamped at the hip ({label} data)", fontsize=9)
    return fig


def fig_ratio(modes: pd.DataFrame, label: str) -> Figure:
    """Tail natural frequencies over the leg-pendulum frequency, every taxon."""
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for g, sub in modes.groupby("group", sort=True):
        first = sub[sub["mode"] == 1]
        ax.scatter(first["leg_frequency_hz"], first["ratio"], s=14, color=_colour(g),
                   label=f"{g}, mode 1: geometric mean "
                         f"{np.exp(np.log(first['ratio']).mean()):.2f}")
        rest = sub[sub["mode"] > 1]
        if len(rest):
            ax.scatter(rest["leg_frequency_hz"], rest["ratio"], s=6, color=_colour(g),
                       alpha=0.3, marker="x",
                       label=f"{g}, modes 2-{int(sub['mode'].max())}")
    ax.axhline(1.0, color="k", lw=0.8, label="synchrony: $f_{tail} = f_{leg}$")
    ax.set(xscale="log", yscale="log", xlabel="leg pendulum frequency $\\sqrt{g/L_{leg}}/2\\pi$ (Hz)",
           ylabel="tail frequency / leg frequency",
           title=f"Tail frequencies / leg pendulum, extends section 1.2 ({label} data)")
    # room below the synchrony line for the legend, so it hides no taxon
    lo = float(min(modes["ratio"].min(), 1.0))
    ax.set_ylim(bottom=lo / 6)
    _plain_log_ticks(ax)
    ax.legend(fontsize=6.5, loc="lower right", ncol=2)
    return fig


def fig_simulation(sim: pd.DataFrame, label: str) -> Figure:
    """Tip displacement of the hip-driven tail (:func:`ipsw9.dinosaurs.tail.drive_cases`)."""
    groups = sorted(sim["group"].unique())
    fig, axes = plt.subplots(2, len(groups), figsize=(4.5 * len(groups), 6.4), squeeze=False)
    for col, g in enumerate(groups):
        sub = sim[sim["group"] == g]
        top, bottom = axes[0, col], axes[1, col]
        for case, part in sub.groupby("case"):
            yaw = np.abs(part["hip_yaw_rad"]).max()
            ax = bottom if case.startswith("resonant") else top
            ax.plot(part["t_over_period"], part["tip_y_m"] / yaw, lw=1,
                    label=f"nonlinear, yaw {yaw:.3g} rad")
            if case.endswith("small"):
                ax.plot(part["t_over_period"], part["tip_y_linear_m"] / yaw, "k:", lw=1,
                        label="linear steady state")
        f_leg = sub[sub["case"].str.startswith("stride")]["drive_hz"].iloc[0]
        f_res = sub[sub["case"].str.startswith("resonant")]["drive_hz"].iloc[0]
        top.set(xlabel="time / stride period", ylabel="tip displacement / hip yaw (m/rad)",
                title=f"{g}: {sub['taxon'].iloc[0]}, stride {f_leg:.3g} Hz")
        bottom.set(xlabel="time / drive period", ylabel="tip displacement / hip yaw (m/rad)",
                   title=f"driven at the first tail mode, {f_res:.3g} Hz")
        top.legend(fontsize=7)
        bottom.legend(fontsize=7)
    fig.suptitle("Tail driven by the hip: the block model (1.11) integrated with solve_ivp "
                 f"({label} data)", fontsize=9)
    fig.tight_layout()
    return fig


LIMB_COLOURS = {"biped": "tab:red", "quadruped": "tab:blue", "pooled": "0.3"}


def fig_limb_scaling(taxa: pd.DataFrame, fits: pd.DataFrame) -> Figure:
    """Real limb data: body mass on femoral circumference per gait, with the OLS lines of
    :func:`ipsw9.dinosaurs.limbs.limb_scaling` (``fits``; nothing refitted)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.8), constrained_layout=True)
    ols = fits[(fits["parameter"] == "slope") & (fits["ci_method"] == "t")].set_index("group")
    icpt = fits[(fits["parameter"] == "intercept") & (fits["ci_method"] == "t")].set_index("group")
    for g, d in taxa.groupby("group"):
        ax.scatter(d["femur_circumference_mm"], d["body_mass_kg"], s=14, alpha=0.7,
                   color=LIMB_COLOURS[g], label=f"{g} (n = {len(d)})")
    xs = np.geomspace(taxa["femur_circumference_mm"].min(), taxa["femur_circumference_mm"].max())
    for g in ("biped", "quadruped", "pooled"):
        b, c = ols.loc[g, "estimate"], icpt.loc[g, "estimate"]
        ax.plot(xs, 10 ** (c + b * np.log10(xs)), color=LIMB_COLOURS[g], lw=1.5,
                ls="--" if g == "pooled" else "-",
                label=f"OLS {g}: slope {b:.2f} [{ols.loc[g, 'ci_low']:.2f}, "
                      f"{ols.loc[g, 'ci_high']:.2f}]")
    ax.set(xscale="log", yscale="log", xlabel="femoral minimum circumference (mm)",
           ylabel="reconstructed body mass (kg)",
           title=f"Real data (MASSTIMATE, Campione & Evans 2020): mass on femur circumference;"
                 f"\npublished slope {PUBLISHED_SLOPE} (Campione & Evans 2012)")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=7, loc="upper left")
    return fig
