"""Section 3.2's SNR goal: denoising from local spectra against f-k and wavelet baselines.

Synthetic sections with known white noise at several SNRs (parameters calibrated on separate
seeds) -> the gain table; the configured section -> the removed noise of each method.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, write_json, write_table
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.denoise import (
    DENOISE_METHODS,
    DENOISE_SCHEMA,
    denoise_experiment,
    denoise_tiled,
    denoise_variants,
    noise_sigma,
)

LABELS = {"st_peaks": "S-transform, retained peaks", "st_threshold": "S-transform, soft threshold",
          "fk_threshold": "f-k threshold", "wavelet_soft": "wavelet soft threshold",
          "curvelet_threshold": "curvelet threshold"}


def grids(p: dict) -> dict[str, dict[str, list[float]]]:
    """Each method's parameter grid from the config section."""
    return {"st_peaks": {"lambda": p["st_lambda"], "width": p["st_width"]},
            "st_threshold": {"lambda": p["st_threshold_lambda"]},
            "fk_threshold": {"lambda": p["fk_lambda"]},
            "wavelet_soft": {"lambda": p["wavelet_lambda"]},
            "curvelet_threshold": {"lambda": p["curvelet_lambda"]}}


def lateral_correlation(x: np.ndarray) -> float:
    """Correlation of neighbouring traces: ~0 for white noise, high for reflections."""
    a, b = x[:, :-1].ravel(), x[:, 1:].ravel()
    return float(np.corrcoef(a, b)[0, 1])


def verdict(table) -> list[str]:
    """Per input SNR: the best method by mean gain, and whether each S-transform denoiser beats
    the better baseline with its paired 95% interval above 0 (or loses, below 0)."""
    out = []
    for snr, d in table.groupby("snr_in_db"):
        best = d.loc[d["gain_db"].idxmax()]
        parts = [f"{snr:g} dB: best {best['method']} (+{best['gain_db']:.1f} dB)"]
        for m in ("st_peaks", "st_threshold"):
            r = d[d["method"] == m].iloc[0]
            word = ("beats" if r["diff_vs_best_baseline_ci_low"] > 0 else
                    "loses to" if r["diff_vs_best_baseline_ci_high"] < 0 else "ties")
            parts.append(f"{m} {word} {r['best_baseline']} ({r['diff_vs_best_baseline_db']:+.1f})")
        out.append("; ".join(parts))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True, help="the prepared section (image.npy)")
    ap.add_argument("--meta", required=True, help="image.json (synthetic or real)")
    ap.add_argument("--table", required=True, help="denoise.parquet")
    ap.add_argument("--stats", required=True, help="denoise.json")
    ap.add_argument("--fig", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    opts = {"gamma": p["gamma"], "voices": p["voices"], "n_peaks": p["n_peaks"]}
    shape = tuple(p["shape"])
    seeds = [p["seed"] + i for i in range(p["n_seeds"])]
    cal = [p["seed"] + 1_000_000 + i for i in range(p["n_calibration_seeds"])]
    g = grids(p)
    t0 = time.perf_counter()
    table, chosen = denoise_experiment(shape, p["snrs"], seeds, cal, g, p["model"], **opts)
    log.info("synthetic experiment: %.1f s; chosen %s", time.perf_counter() - t0, chosen)
    write_table(table, a.table, DENOISE_SCHEMA)

    img = np.load(a.image).astype(float)
    meta = read_json(a.meta)
    sigma = noise_sigma(img)
    out, section = {}, {}
    for m in DENOISE_METHODS:
        only = {k: [v] for k, v in chosen[m].items()}  # the calibrated setting alone

        def one(tile: np.ndarray, m: str = m, only: dict = only) -> np.ndarray:
            return denoise_variants(m, tile, sigma, only, **opts)[0][0]

        t1 = time.perf_counter()
        # The S-transform denoisers stream every voice of the image: tiled on large sections.
        out[m] = denoise_tiled(img, one, p["tile"]) if m.startswith("st_") else one(img)
        removed = img - out[m]
        section[m] = {"seconds": time.perf_counter() - t1, "setting": chosen[m],
                      "removed_rms_over_sigma": float(removed.std() / sigma),
                      "removed_lateral_correlation": lateral_correlation(removed),
                      "kept_lateral_correlation": lateral_correlation(out[m])}
    stats = {"sigma_hat": sigma, "section_shape": list(img.shape),
             "section_lateral_correlation": lateral_correlation(img),
             "synthetic_section": bool(meta.get("synthetic", False)),
             "calibrated": chosen, "section": section, "shape": list(shape),
             "reported_seeds": seeds, "calibration_seeds": cal, "verdict": verdict(table)}
    write_json(stats, a.stats)

    fig, ax = plt.subplots(2, 6, figsize=(21, 7), constrained_layout=True)
    v = np.percentile(np.abs(img), 99)
    ax[0, 0].imshow(img, cmap="gray", aspect="auto", vmin=-v, vmax=v)
    ax[0, 0].set_title(f"section (sigma_hat = {sigma:.3g})", fontsize=9)
    # The removed parts on their own (shared) scale: on real sections they are far weaker than
    # the reflections and would be a flat grey at the section's scale.
    rv = float(np.percentile(np.abs([img - out[m] for m in DENOISE_METHODS]), 99))
    for j, m in enumerate(DENOISE_METHODS, start=1):
        ax[0, j].imshow(out[m], cmap="gray", aspect="auto", vmin=-v, vmax=v)
        ax[0, j].set_title(f"{LABELS[m]}", fontsize=9)
        ax[1, j].imshow(img - out[m], cmap="gray", aspect="auto", vmin=-rv, vmax=rv)
        s = section[m]
        ax[1, j].set_title(f"removed (x{v / rv:.1f} the section's scale): rms "
                           f"{s['removed_rms_over_sigma']:.2f} sigma_hat,\ntrace corr "
                           f"{s['removed_lateral_correlation']:.2f}", fontsize=8)
    for m in DENOISE_METHODS:
        d = table[table["method"] == m]
        ax[1, 0].errorbar(d["snr_in_db"], d["gain_db"],
                          yerr=[d["gain_db"] - d["gain_db_ci_low"],
                                d["gain_db_ci_high"] - d["gain_db"]],
                          marker="o", capsize=3, label=LABELS[m])
    ax[1, 0].set(xlabel="input SNR (dB)", ylabel="SNR gain (dB), 95% CI",
                 title=f"synthetic {shape[0]}x{shape[1]}, {len(seeds)} seeds")
    ax[1, 0].legend(fontsize=7)
    for axj in list(ax[0]) + list(ax[1, 1:]):
        axj.grid(False)
    kind = "synthetic section" if stats["synthetic_section"] else "real section"
    fig.suptitle(f"Denoising from local spectra (section 3.2's goal): top, the {kind} and each "
                 f"method's output; bottom, SNR gains on planted noise and what each removed\n"
                 + "\n".join(stats["verdict"]), fontsize=9)
    save_figure(fig, a.fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
