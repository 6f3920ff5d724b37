"""Scatter: the attribute maps of this tile's phase-randomised surrogates (the layer test's null).

Surrogate ``i`` goes to tile ``i mod n_tiles`` and has its own random stream, so the null is the
same whatever the number of tiles.  Output: ``(n, 6, Ny, Nx)`` float32 (4 peak attributes of
``attribute_maps``, 2 trace attributes), surrogates in increasing index, a JSON sidecar (which
surrogates) and the job's clock.  The peaks are picked as the data's were (``--peak-stats``:
method and width of the pipeline's pick).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, write_json
from ipsw9.seismic.layers import write_surrogate_maps
from ipsw9.seismic.resources import compiled_here
from ipsw9.seismic.stransform import open_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--peak-stats", required=True, help="peaks_stats.json (how peaks were picked)")
    ap.add_argument("--tile", type=int, required=True)
    ap.add_argument("--n-tiles", type=int, required=True)
    ap.add_argument("--memory-mb", type=float, required=True)
    ap.add_argument("--maps", required=True)
    ap.add_argument("--stats", required=True)
    ap.add_argument("--timing", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image)  # as stored: write_surrogate_maps needs its amplitude spectrum
    cube = open_cube(a.cube).meta
    picked = read_json(a.peak_stats)
    mine = list(range(a.tile, p["n_surrogates"], a.n_tiles))
    t0, c0 = time.perf_counter(), time.process_time()
    write_surrogate_maps(img, a.maps, np.asarray(cube["ky_index"]), np.asarray(cube["kx_index"]),
                         mine, seed=p["seed"], gamma=cube["gamma"], method=picked["method"],
                         sig=picked["pick_sig"], memory_mb=a.memory_mb,
                         voices=p["surrogate_voices"], n_sd=p["surrogate_n_sd"])
    write_json({"tile": a.tile, "surrogates": mine}, a.stats)
    write_json({"seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
                "numba_compiled": compiled_here()}, a.timing)
    log.info("surrogates %s done", mine)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
