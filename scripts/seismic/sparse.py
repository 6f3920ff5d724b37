"""Gather, issue 3 (section 3.6): band-limited (non-redundant) voices vs the full cube."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, save_npy, write_json
from ipsw9.seismic.peaks import first_peaks_from_table
from ipsw9.seismic.sparse import band_limited_speed, dominant_comparison
from ipsw9.seismic.stransform import open_cube, write_tile_index


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--meta", required=True, help="image.json (the section's shape)")
    ap.add_argument("--peaks", required=True, help="the full cube's peaks.parquet")
    ap.add_argument("--sides", nargs="+", required=True, help="band-limited tile sidecars")
    ap.add_argument("--timings", nargs="+", required=True, help="band-limited tiles' timing")
    ap.add_argument("--full-timings", nargs="+", required=True, help="transform tiles' timing")
    ap.add_argument("--memory-mb", type=float, required=True)
    ap.add_argument("--stats", required=True, help="sparse.json")
    ap.add_argument("--timing", required=True, help="CPU seconds and speed-ups (JSON)")
    ap.add_argument("--index", required=True, help="the band-limited tiles' cube index")
    ap.add_argument("--dominant", required=True, help="(5, Ny, Nx) dominant peaks (.npy)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    shape = tuple(read_json(a.meta)["shape"])
    sides = [read_json(t) for t in a.sides]
    write_tile_index(a.sides, a.index)
    stats, dominant = dominant_comparison(
        open_cube(a.index), first_peaks_from_table(a.peaks, shape), gamma=sides[0]["gamma"],
        n_sd=p["n_sd"], memory_mb=a.memory_mb / 4,
        tiles=[s["band_limited"] for s in sides])
    timing = band_limited_speed([read_json(t) for t in a.full_timings],
                                [read_json(t) for t in a.timings])
    write_json(stats, a.stats)
    write_json(timing, a.timing)
    save_npy(dominant.astype(np.float32), a.dominant)
    log.info("%s\n%s", stats, timing)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
