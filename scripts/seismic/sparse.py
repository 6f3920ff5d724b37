"""Gather, issue 3 (section 3.6): band-limited (non-redundant) voices vs the full cube."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import TableSchema, validate_table, write_json
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.peaks import PEAKS_SCHEMA, peaks_from_cube
from ipsw9.seismic.sparse import redundancy
from ipsw9.seismic.stransform import open_cube, write_tile_index


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--tiles", nargs="+", required=True, help="band-limited tile sidecars")
    ap.add_argument("--peaks", required=True, help="the full cube's peaks.parquet")
    ap.add_argument("--memory-mb", type=float, default=256.0)
    ap.add_argument("--meta", default=None, help="image.json (data kind for the figure title)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--fig", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image, mmap_mode="r")
    ny, nx = img.shape
    cube = json.loads(Path(a.cube).read_text())
    ky, kx, gamma = np.asarray(cube["ky_index"]), np.asarray(cube["kx_index"]), cube["gamma"]
    n_sd = p.get("n_sd", 5.0)
    tiles = [json.loads(Path(t).read_text()) for t in a.tiles]
    bl = [t["band_limited"] for t in tiles]
    t_full = sum(b["cpu_seconds_full_compute"] for b in bl)
    t_coarse = sum(b["cpu_seconds_coarse"] for b in bl)
    t_interp = t_coarse + sum(b["cpu_seconds_interpolation"] for b in bl)
    index = Path(a.out).with_name("sparse_cube.json")
    write_tile_index(a.tiles, index)
    sparse_cube = open_cube(index)
    # Dominant peak: the first pick of Gaussian subtraction, on the band-limited cube and (the
    # same first pick) rank 0 of the full cube's peaks.
    ps = peaks_from_cube(sparse_cube, 1, gamma=gamma, memory_mb=a.memory_mb / 4)
    d_sparse = np.stack([ps.ky[:, 0], ps.kx[:, 0]]).reshape(2, ny, nx)
    # Only the columns used (validated against their declarations), then rank 0 by pixel.
    cols = ("y", "x", "rank", "ky", "kx")
    # Rank 0 only, filtered while reading (a quarter of the table), validated as read_table does.
    first = validate_table(
        pd.read_parquet(a.peaks, columns=list(cols), filters=[("rank", "==", 0)]),
        TableSchema(columns=tuple(c for c in PEAKS_SCHEMA.columns if c.name in cols),
                    allow_extra=False, unique=("y", "x", "rank")), source=a.peaks)
    if len(first) != ny * nx:
        raise ValueError(f"{a.peaks}: rank 0 holds {len(first)} pixels; expected {ny} x {nx}")
    idx = first["y"].to_numpy() * nx + first["x"].to_numpy()
    d_full = np.empty((2, ny * nx))
    d_full[0, idx], d_full[1, idx] = first["ky"].to_numpy(), first["kx"].to_numpy()
    d_full = d_full.reshape(2, ny, nx)
    del first
    step = float(np.diff(ky).min() / ny)
    dk = np.hypot(*(d_full - d_sparse))
    # Peaks at k and at its mirror -k are the same peak (kx = 0 line): compare sign-free.
    dk = np.minimum(dk, np.hypot(d_full[0] + d_sparse[0], d_full[1] - d_sparse[1]))
    red = redundancy(img.shape, ky, kx, gamma, n_sd)
    rel = max(b["max_abs_difference"] for b in bl) / max(b["max_amplitude"] for b in bl)
    stats = {
        "n_sd": n_sd, "seconds_full": t_full, "seconds_coarse": t_coarse,
        "seconds_coarse_plus_interpolation": t_interp,
        "seconds_are": "CPU seconds summed over the tiles: the transform's compute (no disk "
                       "writes) vs the band-limited voices' coarse FFTs (+ interpolation)",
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
