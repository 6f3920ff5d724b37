"""Issue 3 (section 3.6): band-limited (non-redundant) voices vs the full cube - speed, agreement."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import write_json
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.peaks import gaussian_subtraction
from ipsw9.seismic.sparse import redundancy, sparse_stransform2d
from ipsw9.seismic.stransform import stransform2d


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--meta", default=None, help="image.json (data kind for the figure title)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--fig", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    cube = json.loads(Path(a.cube).read_text())
    ky, kx, gamma = np.asarray(cube["ky_index"]), np.asarray(cube["kx_index"]), cube["gamma"]
    n_sd = p.get("n_sd", 5.0)
    ny, nx = img.shape
    t0 = time.perf_counter()
    full = np.abs(stransform2d(img, ky, kx, gamma, precision="single"))
    t_full = time.perf_counter() - t0
    t0 = time.perf_counter()
    sparse_stransform2d(img, ky, kx, gamma, n_sd=n_sd, interpolate=False)
    t_coarse = time.perf_counter() - t0
    t0 = time.perf_counter()
    interp = sparse_stransform2d(img, ky, kx, gamma, n_sd=n_sd)
    t_interp = time.perf_counter() - t0

    def dominant(amp: np.ndarray) -> np.ndarray:
        spec = amp.reshape(ky.size * kx.size, -1).T.reshape(-1, ky.size, kx.size)
        pk = gaussian_subtraction(spec, ky / ny, kx / nx, 1, gamma=gamma)
        return np.stack([pk.ky[:, 0], pk.kx[:, 0]]).reshape(2, ny, nx)

    d_full, d_sparse = dominant(full), dominant(interp)
    step = float(np.diff(ky).min() / ny)
    dk = np.hypot(*(d_full - d_sparse))
    # Peaks at k and at its mirror -k are the same peak (kx = 0 line): compare sign-free.
    dk = np.minimum(dk, np.hypot(d_full[0] + d_sparse[0], d_full[1] - d_sparse[1]))
    red = redundancy(img.shape, ky, kx, gamma, n_sd)
    rel = float(np.abs(full - interp).max() / full.max())
    stats = {
        "n_sd": n_sd, "seconds_full": t_full, "seconds_coarse": t_coarse,
        "seconds_coarse_plus_interpolation": t_interp,
        "speedup_coarse": t_full / t_coarse, "speedup_with_interpolation": t_full / t_interp,
        **{f"redundancy_{k}": v for k, v in red.items()},
        "max_relative_amplitude_difference": rel,
        "dominant_agreement_within_half_step": float((dk <= 0.5 * step).mean()),
        "dominant_agreement_within_one_step": float((dk <= step + 1e-12).mean()),
        "median_dominant_difference_cps": float(np.median(dk)),
        "ky_step_cps": step,
    }
    write_json(stats, a.out)
    log.info("%s", stats)
    fig, ax = plt.subplots(1, 3, figsize=(16, 3.4), constrained_layout=True)
    w_full = np.hypot(*d_full)
    for axj, arr, title in ((ax[0], w_full, "dominant |k|, full cube"),
                            (ax[1], np.hypot(*d_sparse), "dominant |k|, band-limited voices")):
        im = axj.imshow(arr, aspect="auto", vmin=0, vmax=np.percentile(w_full, 99.5))
        axj.set_title(title)
        axj.grid(False)
        fig.colorbar(im, ax=axj, fraction=0.03, label="cycles/sample")
    im = ax[2].imshow(dk / step, aspect="auto", cmap="magma", vmin=0, vmax=2)
    ax[2].set_title(f"difference (ky steps); agree <= 1 step: "
                    f"{stats['dominant_agreement_within_one_step']:.1%}")
    ax[2].grid(False)
    fig.colorbar(im, ax=ax[2], fraction=0.03, label="|k_full - k_sparse| / ky step")
    for axj in ax:
        axj.set(xlabel="trace", ylabel="sample (row)")
    kind = ""
    if a.meta:
        kind = ("synthetic section" if json.loads(Path(a.meta).read_text()).get("synthetic")
                else "real section")
        kind = f"; {kind}"
    fig.suptitle(f"Issue 3 (section 3.6): band-limited voices on coarse grids vs the full cube"
                 f" ({ny} x {nx}{kind}): {stats['speedup_coarse']:.1f}x faster without and "
                 f"{stats['speedup_with_interpolation']:.1f}x with interpolation, "
                 f"{stats['redundancy_ratio']:.1f}x fewer samples", fontsize=10)
    save_figure(fig, a.fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
