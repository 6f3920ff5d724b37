"""Gather: the row tiles' peaks -> peaks.parquet and its stats; Figures 3.2 and 3.3."""

from __future__ import annotations

import argparse
import itertools
import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import atomic_path, validate_table, write_json
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.peaks import PEAKS_SCHEMA, PEAKSET_FIELDS, PeakSet, gaussian_subtraction
from ipsw9.seismic.stransform import open_cube

CHUNK_PIXELS = 1 << 18  # pixels per row group written (~100 MB of table in pandas)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--tiles", nargs="+", required=True,
                    help="row tiles' (5, pixels, n_peaks) arrays, in row order")
    ap.add_argument("--tile-stats", nargs="+", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--stats", required=True)
    ap.add_argument("--fig-spectrum", required=True)
    ap.add_argument("--fig-subtraction", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    meta = json.loads(open(a.meta).read())
    cube = open_cube(a.cube)
    nky, nkx, ny, nx = cube.shape
    gamma = cube.meta["gamma"]
    n_peaks = p.get("n_peaks", 4)
    tiles = [json.loads(open(t).read()) for t in a.tile_stats]
    rows = [t["rows"] for t in tiles]
    if rows[0][0] != 0 or rows[-1][1] != ny or any(
            r[1] != s[0] for r, s in itertools.pairwise(rows)):
        raise ValueError(f"row tiles {rows} do not cover the image's {ny} rows once, in order")
    # Tile by tile, chunk by chunk, into one Parquet file: memory of one chunk's table.
    with atomic_path(a.out) as tmp:
        writer = None
        for path, (y0, y1) in zip(a.tiles, rows):
            arr = np.load(path)
            if arr.shape != (len(PEAKSET_FIELDS), (y1 - y0) * nx, n_peaks):
                raise ValueError(f"{path}: shape {arr.shape}, expected "
                                 f"{(len(PEAKSET_FIELDS), (y1 - y0) * nx, n_peaks)}")
            step = max(1, CHUNK_PIXELS // nx) * nx  # whole image rows per row group
            for p0 in range(0, (y1 - y0) * nx, step):
                p1 = min((y1 - y0) * nx, p0 + step)
                yy, xx = np.divmod(np.arange(y0 * nx + p0, y0 * nx + p1), nx)
                df = validate_table(PeakSet(*arr[:, p0:p1]).to_frame(yy, xx), PEAKS_SCHEMA,
                                    source=f"{a.out} (rows {yy[0]}-{yy[-1]})")
                table = pa.Table.from_pandas(df[list(PEAKS_SCHEMA.names)], preserve_index=False)
                if writer is None:
                    writer = pq.ParquetWriter(tmp, table.schema)
                writer.write_table(table)
                del df, table
            del arr
        writer.close()
    dt = sum(t["seconds"] for t in tiles)
    write_json({"pixels": ny * nx, "voices": nky * nkx, "seconds": dt,
                "cpu_seconds": sum(t["cpu_seconds"] for t in tiles), "n_tiles": len(tiles),
                "pixels_per_second": ny * nx / dt, "method": p.get("method", "subtraction"),
                "n_peaks": n_peaks}, a.stats)
    log.info("%d pixels x %d peaks from %d tiles in %.2f s (%.0f px/s)", ny * nx, n_peaks,
             len(tiles), dt, ny * nx / dt)

    # Figure 3.2: one pixel's local spectrum (full plane by S[-k] = conj S[k]).
    y0, x0 = ny // 2, nx // 2
    spec = cube.pixel(y0, x0)
    ky, kx = cube.ky_cps, cube.kx_cps
    unit = "Hz" if meta["sample_unit"] == "s" else "1/m"
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    # The half plane kx >= 0 and its mirror |S(-k)| = |S(k)| (real image).
    im = ax[0].pcolormesh(kx, ky, spec, shading="nearest", cmap="viridis")
    ax[0].pcolormesh(-kx[::-1], -ky[::-1], spec[::-1, ::-1], shading="nearest", cmap="viridis",
                     vmin=im.norm.vmin, vmax=im.norm.vmax)
    ax[0].set(xlabel="kx (cycles/trace)", ylabel="ky (cycles/sample)",
              title=f"local spectrum |S| at pixel ({y0}, {x0})")
    ax[0].locator_params(axis="x", nbins=5)
    fig.colorbar(im, ax=ax[0], label="|S| (image amplitude units)")
    ax[1].plot(ky / meta["sample_interval"], spec.max(axis=1), "k.-")
    ax[1].set(xlabel=f"ky ({unit})", ylabel="max over kx of |S|", title="profile over ky")
    kind = "synthetic section" if meta.get("synthetic") else "real section"
    fig.suptitle(f"Proceedings Figure 3.2 reproduced: a local spectrum, eq. (3.1), gamma = {gamma:g}"
                 f" ({kind}, {ny} x {nx}; {nky} x {nkx} voices)", fontsize=10)
    save_figure(fig, a.fig_spectrum)

    # Figure 3.3: the subtraction sequence at that pixel.
    trace: list[np.ndarray] = []
    one = gaussian_subtraction(spec[None].astype(float), ky, kx, n_peaks, gamma=gamma, trace=trace)
    fig, axes = plt.subplots(1, len(trace), figsize=(2.6 * len(trace), 3.3), sharey=True,
                             constrained_layout=True)
    vmax = float(spec.max())
    for j, (axj, r) in enumerate(zip(axes, trace)):
        im = axj.pcolormesh(kx, ky, r[0], shading="nearest", vmin=0, vmax=vmax, cmap="viridis")
        if j < n_peaks:
            axj.plot(one.kx[0, j], one.ky[0, j], "r+", ms=10)
        axj.set(title="spectrum" if j == 0 else f"after {j} peak{'s' * (j > 1)}",
                xlabel="kx (c/trace)")
    axes[0].set_ylabel("ky (cycles/sample)")
    fig.colorbar(im, ax=list(axes), fraction=0.02, label="residual |S|")
    fig.suptitle(f"Proceedings Figure 3.3 reproduced: Gaussian subtraction at pixel ({y0}, {x0}),"
                 f" red + = picked peak, removed with its mirror -k ({kind})", fontsize=10)
    save_figure(fig, a.fig_subtraction)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
