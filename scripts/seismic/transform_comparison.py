"""Sections 3.5-3.6: S-transform, band-limited voices, DOST, Gabor and oriented Morlet, scored alike.

Same voice grid, peak picker and layer detector for every transform; the synthetic section's
planted boundaries and planted plane-wave images are the truth.
"""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import write_table
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.compare_transforms import (
    TRANSFORM_SCHEMA,
    TRANSFORM_TIMING_SCHEMA,
    compare_transforms,
)
from ipsw9.seismic.stransform import voice_grid
from ipsw9.seismic.transforms import TRANSFORMS, local_amplitude_cube

LABELS = {"stransform": "S-transform", "band_limited": "band-limited voices", "dost": "DOST",
          "gabor": "Gabor (fixed window)", "morlet": "oriented Morlet CWT"}


def verdict(df) -> str:
    """Which transform is best for what, from the table."""
    def top(col: str, low: bool = False) -> str:
        best = df[col].min() if low else df[col].max()
        tied = df[np.isclose(df[col], best, rtol=1e-9, atol=0)]  # ties are all named
        return f"{', '.join(LABELS[n] for n in tied['transform'])} ({best:.3g})"

    others = df[df["transform"] != "stransform"]
    close = others.loc[others["spectrum_correlation"].idxmax()]
    return (f"best dominant-peak recovery: {top('dominant_found')}; secondary: "
            f"{top('secondary_recall')}; layer F1: {top('boundary_f1')}; least storage: "
            f"{top('storage_ratio', low=True)}; fastest: {top('speedup_vs_stransform')}; "
            f"closest to the S-transform: {LABELS[close['transform']]} "
            f"(correlation {close['spectrum_correlation']:.3f})")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True, help="the synthetic section (section.npy)")
    ap.add_argument("--boundaries", required=True, help="its planted boundaries (.npy)")
    ap.add_argument("--table", required=True, help="transform_comparison.parquet")
    ap.add_argument("--timing", required=True, help="its wall-clock columns (Parquet)")
    ap.add_argument("--fig", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    truth = np.load(a.boundaries)
    v = p["voices"]
    ky, kx = voice_grid(img.shape, v["ky_max"], v["n_ky"], v["kx_max"], v["n_kx"])
    tp = {"gabor_sigma_f": p["gabor_sigma_f"], "morlet_epsilon": p["morlet_epsilon"],
          "n_sd": p["n_sd"]}
    df = compare_transforms(img, truth, ky, kx, gamma=p["gamma"], n_planted=p["n_planted"],
                            planted_size=p["planted_size"], planted_noise=p["planted_noise"],
                            n_surrogates=p["n_surrogates"], seed=p["seed"],
                            n_peaks=p["n_peaks"], layers=p["layers"], params=tp)
    log.info("comparison:\n%s", df.to_string())
    write_table(df[TRANSFORM_SCHEMA.names], a.table, TRANSFORM_SCHEMA)
    write_table(df[TRANSFORM_TIMING_SCHEMA.names], a.timing, TRANSFORM_TIMING_SCHEMA)

    ny, nx = img.shape
    py, px = ny // 2, nx // 3
    fig, ax = plt.subplots(2, 5, figsize=(18, 7), constrained_layout=True)
    ext = [kx[0] / nx, kx[-1] / nx, ky[-1] / ny, ky[0] / ny]
    for j, name in enumerate(TRANSFORMS):
        cube = local_amplitude_cube(name, img, ky, kx, gamma=p["gamma"], params=tp)
        ax[0, j].imshow(cube[:, :, py, px], aspect="auto", extent=ext, cmap="viridis")
        ax[0, j].set(title=f"{LABELS[name]}: pixel ({py}, {px})", xlabel="kx (cycles/sample)",
                     ylabel="ky (cycles/sample)")
        ax[0, j].grid(False)
    names = [LABELS[t] for t in df["transform"]]
    x = np.arange(len(df))
    for off, col, lab in ((-0.2, "dominant_found", "dominant found"),
                          (0.2, "secondary_recall", "secondary recall")):
        lo, hi = df[f"{col}_ci_low"], df[f"{col}_ci_high"]
        ax[1, 0].bar(x + off, df[col], 0.4, yerr=[df[col] - lo, hi - df[col]], capsize=3,
                     label=lab)
    ax[1, 0].set(title=f"peaks on {p['n_planted']} planted images (95% CI)", ylim=(0, 1))
    ax[1, 0].legend(fontsize=7)
    ax[1, 1].bar(x, df["boundary_f1"], 0.6)
    ax[1, 1].set(title=f"layer-boundary F1 (planted, {p['n_surrogates']} surrogates)",
                 ylim=(0, 1))
    ax[1, 2].bar(x - 0.2, df["storage_ratio"], 0.4, label="storage / S-transform")
    ax[1, 2].bar(x + 0.2, 1 / df["speedup_vs_stransform"], 0.4, label="time / S-transform")
    ax[1, 2].set(yscale="log", title="cost, measured in this run")
    ax[1, 2].legend(fontsize=7)
    ax[1, 3].bar(x - 0.2, df["spectrum_correlation"], 0.4, label="spectrum correlation")
    ax[1, 3].bar(x + 0.2, df["dominant_agreement"], 0.4, label="dominant peak agrees")
    ax[1, 3].set(title="issue 3: agreement with the full S-transform", ylim=(0, 1.05))
    ax[1, 3].legend(fontsize=7)
    for axj in ax[1, :4]:
        axj.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    ax[1, 4].axis("off")
    ax[1, 4].text(0, 0.5, "\n".join(
        f"{LABELS[r.transform]}: {r.values:,} values, {r.cube_seconds:.3f} s"
        for r in df.itertuples()), fontsize=8, va="center")
    fig.suptitle(f"Transforms of sections 3.5-3.6 on the same voice grid ({len(ky)} x {len(kx)}"
                 f" voices, synthetic {ny} x {nx} section), same peak picker and layer detector\n"
                 f"{verdict(df)}", fontsize=9)
    save_figure(fig, a.fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
