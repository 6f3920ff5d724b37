"""Scatter: the S-transform denoisers on part ``--part`` of ``--n-parts`` of the section's
windows -> ``(windows, 2, tile, tile)`` float64 .npy (st_peaks, st_threshold; a part may hold
no window, and a section no larger than one tile is one window, the section itself).

The windows are :func:`~ipsw9.seismic.denoise.tile_corners` in blending order, split into
contiguous parts (:func:`~ipsw9.seismic.denoise.tile_part`); the gather
(denoise_section_seismic) blends every part's windows as one process would, bit for bit.  The
settings are the synthetic experiment's calibrated ones (``--calibration``).  No table here:
the job stays light (CONTRIBUTING rule 11).  The job's clock goes to ``--timing``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, save_npy, write_json
from ipsw9.seismic.denoise import section_st_tiles


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    params_arg(ap)
    ap.add_argument("--image", required=True, help="the prepared section (image.npy)")
    ap.add_argument("--calibration", required=True, help="denoise_calibration.json")
    ap.add_argument("--part", type=int, required=True, help="this job's part of the windows")
    ap.add_argument("--n-parts", type=int, required=True, help="parts in all")
    ap.add_argument("--tiles", required=True, help="the part's denoised windows (.npy)")
    ap.add_argument("--timing", required=True, help="wall and CPU seconds (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image)  # as stored (float32): no float64 copy held beside the windows
    cal = read_json(a.calibration)
    t0, c0 = time.perf_counter(), time.process_time()
    tiles = section_st_tiles(img, cal["calibrated"], tile=p["tile"], gamma=p["gamma"],
                             voices=p["voices"], n_peaks=p["n_peaks"], part=a.part,
                             n_parts=a.n_parts, methods=cal["methods"])
    save_npy(tiles, a.tiles)
    dt = time.perf_counter() - t0
    write_json({"seconds": dt, "cpu_seconds": time.process_time() - c0}, a.timing)
    log.info("part %d of %d: %d windows in %.1f s", a.part, a.n_parts, len(tiles), dt)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
