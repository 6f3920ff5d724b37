"""Scatter: peaks of one row tile of the cube (all voices of those pixels) -> (5, pixels, n) .npy.

Rows of the array: ky, kx, amplitude, sigma, energy_fraction (PeakSet fields); the gather
writes the table.  No table here keeps the job light (time and memory).  The rows picked go to
``--stats``, the job's clock to ``--timing``.
"""

from __future__ import annotations

import argparse
import time

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import write_json
from ipsw9.seismic.peaks import row_tiles, write_peak_tile
from ipsw9.seismic.resources import compiled_here
from ipsw9.seismic.stransform import open_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--tile", type=int, required=True)
    ap.add_argument("--n-tiles", type=int, required=True)
    ap.add_argument("--memory-mb", type=float, required=True)
    ap.add_argument("--peaks", required=True, help="(5, pixels, n_peaks) float64 .npy")
    ap.add_argument("--stats", required=True, help="rows and pixels of the tile (JSON)")
    ap.add_argument("--timing", required=True, help="wall and CPU seconds (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    cube = open_cube(a.cube)
    _, _, ny, nx = cube.shape
    y0, y1 = row_tiles(ny, a.n_tiles)[a.tile]
    t0, c0 = time.perf_counter(), time.process_time()
    # An eighth of the budget for the block of spectra: the interpreter with numpy, scipy,
    # pandas (ipsw9.io) and numba takes most of it.  The peaks go to disk block by block.
    write_peak_tile(cube, a.peaks, p["n_peaks"], rows=(y0, y1), method=p["method"],
                    sig=p["pick_sig"], memory_mb=a.memory_mb / 8,
                    derived_widths=p["derived_widths"])
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    write_json({"rows": [y0, y1], "pixels": (y1 - y0) * nx}, a.stats)
    write_json({"seconds": dt, "cpu_seconds": cpu, "numba_compiled": compiled_here()}, a.timing)
    log.info("tile %d rows %d-%d: %d pixels in %.2f s", a.tile, y0, y1, (y1 - y0) * nx, dt)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
