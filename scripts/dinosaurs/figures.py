"""Figures of chapter 1: Figure 1.4, Figure 1.5, tail mode shapes, frequency ratios, driven tail."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from matplotlib.ticker import FuncFormatter
from scipy import stats

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs import scaling as sc
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.tables import INVARIANTS, MODE_SHAPES, SIMULATION, TAIL_MODES
from ipsw9.io import read_table
from ipsw9.plotting import plt, save_figure

COLOURS = {"biped": "tab:red", "quadruped": "tab:blue"}


def _colour(g: str) -> str:
    return COLOURS.get(g, "tab:gray")


def _plain_log_ticks(ax, axes: str = "xy") -> None:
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


def fig_1_4(df, label: str, alpha: float):
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for g, sub in df.groupby("group", sort=True):
        lx, ly = np.log10(sub["leg_length_m"].to_numpy()), np.log10(sub["tail_length_m"].to_numpy())
        ax.scatter(10**lx, 10**ly, s=14, color=_colour(g), label=f"{g} (n = {len(sub)})")
        grid = np.linspace(lx.min(), lx.max(), 50)
        t = stats.t.ppf(1 - alpha / 2, lx.size - 2)
        for method, ls in (("sma", "-"), ("ols", "--")):
            f = sc.fit_line(lx, ly, method, alpha)
            fit = f.predict(grid)
            half = t * np.sqrt(f.resid_var / f.n + (grid - f.x_mean) ** 2 * f.slope_var)
            ax.plot(10**grid, 10**fit, ls, color=_colour(g), lw=1.2,
                    label=f"{g} {method.upper()} slope {f.slope:.2f} "
                          f"[{f.slope_ci[0]:.2f}, {f.slope_ci[1]:.2f}]")
            if method == "sma":
                ax.fill_between(10**grid, 10 ** (fit - half), 10 ** (fit + half),
                                color=_colour(g), alpha=0.15, lw=0)
    ax.set(xscale="log", yscale="log", xlabel="leg length $L_{leg}$ (m)",
           ylabel="tail length $L_{tail}$ (m)",
           title=f"Proceedings Figure 1.4: tail against leg ({label} data)")
    _plain_log_ticks(ax)
    ax.legend(fontsize=6.5, loc="upper left")
    return fig


def fig_1_5(inv, label: str):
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


def fig_modes(shapes, modes, label: str):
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


def fig_ratio(modes, label: str):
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


def fig_simulation(sim, label: str):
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--table", required=True)
    parser.add_argument("--invariants", required=True)
    parser.add_argument("--modes", required=True)
    parser.add_argument("--shapes", required=True)
    parser.add_argument("--simulation", required=True)
    parser.add_argument("--outdir", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    label = "synthetic" if args.params.get("synthetic", True) else "real"
    out = Path(args.outdir)
    df = read_table(args.table, MEASUREMENTS)
    modes = read_table(args.modes, TAIL_MODES)
    save_figure(fig_1_4(df, label, float(args.params.get("alpha", 0.05))), out / "fig_1_4.png")
    save_figure(fig_1_5(read_table(args.invariants, INVARIANTS), label), out / "fig_1_5.png")
    save_figure(fig_modes(read_table(args.shapes, MODE_SHAPES), modes, label),
                out / "fig_tail_modes.png")
    save_figure(fig_ratio(modes, label), out / "fig_frequency_ratio.png")
    save_figure(fig_simulation(read_table(args.simulation, SIMULATION), label),
                out / "fig_tail_simulation.png")
    log.info("wrote figures to %s", out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
