"""k-means pseudosection from the peaks -> classes.npy; panels: section, |k1|, dip, A2/A1, classes."""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_table, save_npy, write_json
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.classify import pseudosection
from ipsw9.seismic.peaks import PEAKS_SCHEMA, peakset_from_frame


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--peaks", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--stats", required=True)
    ap.add_argument("--fig", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image)
    meta = json.loads(open(a.meta).read())
    ps = peakset_from_frame(read_table(a.peaks, PEAKS_SCHEMA), img.shape)
    t0 = time.perf_counter()
    res = pseudosection(ps, img.shape, p.get("n_classes", 6), seed=p.get("seed", 0))
    dt = time.perf_counter() - t0
    save_npy(res.classes, a.out)
    write_json({"n_classes": p.get("n_classes", 6), "seconds": dt,
                "pixels_per_second": img.size / dt, "inertia": res.inertia,
                "class_counts": np.bincount(res.classes.ravel(),
                                            minlength=p.get("n_classes", 6)).tolist(),
                "class_mean_wavenumber_cps": res.centres[:, 0].tolist()}, a.stats)
    log.info("k-means of %d pixels in %.2f s", img.size, dt)
    ny, nx = img.shape
    y0, x0 = meta.get("y_start", 0.0), meta.get("x_start", 0.0)
    ext = [x0, x0 + nx * meta["trace_spacing"], y0 + ny * meta["sample_interval"], y0]
    yl = f"{'time (s)' if meta['sample_unit'] == 's' else 'depth (m)'}"
    n_cls = int(p.get("n_classes", 6))
    panels = [
        (img, "section", "gray", None),
        (ps.wavenumber[:, 0].reshape(img.shape), "dominant |k| (cycles/sample)", "viridis", None),
        (ps.dip_deg[:, 0].reshape(img.shape), "dominant dip (deg, pixel units)", "coolwarm",
         (-45, 45)),
        ((ps.amplitude[:, 1] / np.maximum(ps.amplitude[:, 0], 1e-300)).reshape(img.shape),
         "secondary / dominant amplitude", "magma", (0, 1)),
        (res.classes, f"k-means classes ({n_cls}, ordered by dominant |k|)",
         plt.get_cmap("tab10" if n_cls <= 10 else "viridis", n_cls), (-0.5, n_cls - 0.5)),
    ]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True,
                             constrained_layout=True)
    for axj, (arr, title, cmap, lim) in zip(axes, panels):
        v = np.percentile(np.abs(arr), 99) if title == "section" else None
        kw = {"vmin": -v, "vmax": v} if v else ({"vmin": lim[0], "vmax": lim[1]} if lim else {})
        im = axj.imshow(arr, aspect="auto", cmap=cmap, extent=ext, interpolation="nearest", **kw)
        axj.set(title=title, ylabel=yl)
        axj.grid(False)
        cb = fig.colorbar(im, ax=axj, fraction=0.03)
        if arr is res.classes:
            cb.set_ticks(range(n_cls))
    axes[-1].set_xlabel("distance (m)")
    kind = "synthetic section" if meta.get("synthetic") else "real section"
    fig.suptitle(f"Pseudosection (sections 3.2, 3.4) of the {kind} ({ny} x {nx}): peak attributes"
                 f" and k-means classes", fontsize=10)
    save_figure(fig, a.fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
