"""Section 3.4's comparison: the five peak methods (+ the appendix's) on planted spectra."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import atomic_path, write_table
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.appendix import score_literal
from ipsw9.seismic.peaks import PEAK_METHODS_SCHEMA, PEAK_TIMING_SCHEMA, compare_methods


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--cube", required=True, help="cube index (for its voice grid and gamma)")
    ap.add_argument("--n-peaks", type=int, default=4)
    ap.add_argument("--out", required=True)
    ap.add_argument("--timing", required=True, help="us_per_pixel of each method (Parquet)")
    ap.add_argument("--html", required=True)
    ap.add_argument("--fig", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    cube = json.loads(open(a.cube).read())
    ky = np.asarray(cube["ky_cycles_per_sample"])
    kx = np.asarray(cube["kx_cycles_per_sample"])
    df = compare_methods(p.get("n_spectra", 400), ky, kx, n_peaks=a.n_peaks,
                         gamma=cube["gamma"], seed=p.get("seed", 1), noise=p.get("noise", 0.02),
                         n_lsq=p.get("n_lsq", 40))
    # the appendix's MATLAB as printed, beside the corrected pick_gaus1 (same planted spectra)
    literal = score_literal(p.get("n_spectra", 400), ky, kx, n_peaks=a.n_peaks,
                            gamma=cube["gamma"], seed=p.get("seed", 1), noise=p.get("noise", 0.02))
    df = pd.concat([df, pd.DataFrame([literal])], ignore_index=True)
    # Wall-clock costs go to their own table, so the scores' table is identical between runs.
    write_table(df[PEAK_METHODS_SCHEMA.names], a.out, PEAK_METHODS_SCHEMA)
    write_table(df[PEAK_TIMING_SCHEMA.names], a.timing, PEAK_TIMING_SCHEMA)
    log.info("\n%s", df.to_string())
    with atomic_path(a.html) as tmp:
        tmp.write_text(
            "<h3>Peak methods on planted local spectra (section 3.4)</h3>\n"
            + df.to_html(index=False, float_format=lambda v: f"{v:.4g}", border=0) + "\n")
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    x = np.arange(len(df))
    for off, col, lab in ((-0.2, "dominant_found", "dominant found"),
                          (0.2, "secondary_recall", "secondary found")):
        err = np.vstack([df[col] - df[f"{col}_ci_low"], df[f"{col}_ci_high"] - df[col]])
        ax[0].bar(x + off, df[col], 0.4, yerr=err, capsize=2, label=lab)
    ax[0].set_xticks(x, df["method"], rotation=30, ha="right")
    ax[0].set(ylim=(0, 1.15), ylabel="fraction of spectra",
              title="planted peaks recovered (Wilson 95% CI)")
    ax[0].legend(fontsize=7, loc="upper right", ncol=2)
    ax[1].bar(x, df["us_per_pixel"])
    ax[1].set_yscale("log")
    ax[1].set_xticks(x, df["method"], rotation=30, ha="right")
    ax[1].set(ylabel="microseconds per pixel", title="cost per local spectrum")
    sub = df.set_index("method").loc["gaussian_subtraction"]
    fig.suptitle(f"Section 3.4's peak methods on {int(sub['n_spectra'])} synthetic planted local"
                 f" spectra (3 plane waves each): subtraction finds the dominant peak in "
                 f"{sub['dominant_found']:.0%}, the secondary in {sub['secondary_recall']:.0%}, "
                 f"at {sub['us_per_pixel']:.0f} us/pixel", fontsize=9)
    save_figure(fig, a.fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
