"""Scatter: peaks of one row tile of the cube (all voices of those pixels) -> (5, pixels, n) .npy.

Rows of the array: ky, kx, amplitude, sigma, energy_fraction (PeakSet fields); the gather
writes the table.  No table here keeps the job light (time and memory).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import save_npy, write_json
from ipsw9.seismic.peaks import PEAKSET_FIELDS, peaks_from_cube, row_tiles
from ipsw9.seismic.stransform import open_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--tile", type=int, required=True)
    ap.add_argument("--n-tiles", type=int, required=True)
    ap.add_argument("--memory-mb", type=float, default=256.0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--stats", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    cube = open_cube(a.cube)
    _, _, ny, nx = cube.shape
    y0, y1 = row_tiles(ny, a.n_tiles)[a.tile]
    n_peaks = p.get("n_peaks", 4)
    t0, c0 = time.perf_counter(), time.process_time()
    # An eighth of the budget for the block of spectra: the interpreter with numpy, scipy,
    # pandas (ipsw9.io) and numba takes most of it.
    ps = peaks_from_cube(cube, n_peaks, method=p.get("method", "subtraction"),
                         gamma=cube.meta["gamma"], sig=p.get("pick_sig", 1.5),
                         memory_mb=a.memory_mb / 8, rows=(y0, y1))
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    save_npy(np.stack([getattr(ps, f) for f in PEAKSET_FIELDS]), a.out)
    write_json({"rows": [y0, y1], "pixels": (y1 - y0) * nx, "seconds": dt, "cpu_seconds": cpu},
               a.stats)
    log.info("tile %d rows %d-%d: %d pixels in %.2f s", a.tile, y0, y1, (y1 - y0) * nx, dt)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
