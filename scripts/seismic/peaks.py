"""Gather: the row tiles' peaks -> peaks.parquet, its stats and timing, and the example pixel of
Figures 3.2 and 3.3 (its spectrum and subtraction sequence)."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, write_json
from ipsw9.seismic.peaks import subtraction_example, write_peaks_table
from ipsw9.seismic.stransform import open_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--tiles", nargs="+", required=True,
                    help="row tiles' (5, pixels, n_peaks) arrays, in row order")
    ap.add_argument("--tile-stats", nargs="+", required=True)
    ap.add_argument("--tile-timings", nargs="+", required=True)
    ap.add_argument("--peaks", required=True, help="peaks.parquet")
    ap.add_argument("--stats", required=True, help="what was picked, how (JSON)")
    ap.add_argument("--timing", required=True, help="the tiles' seconds (JSON)")
    ap.add_argument("--example", required=True, help="Figures 3.2/3.3's pixel (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    cube = open_cube(a.cube)
    nky, nkx, ny, nx = cube.shape
    tiles = [read_json(t) for t in a.tile_stats]
    write_peaks_table(a.tiles, [t["rows"] for t in tiles], (ny, nx), p["n_peaks"], a.peaks)
    # How the peaks were picked: read by the layer test (the same picker on its surrogates).
    write_json({"pixels": ny * nx, "voices": nky * nkx, "n_tiles": len(tiles),
                "method": p["method"], "pick_sig": p["pick_sig"], "n_peaks": p["n_peaks"],
                "derived_widths": p["derived_widths"]},
               a.stats)
    clocks = [read_json(t) for t in a.tile_timings]
    dt = sum(t["seconds"] for t in clocks)
    write_json({"seconds": dt, "cpu_seconds": sum(t["cpu_seconds"] for t in clocks),
                "pixels_per_second": ny * nx / dt}, a.timing)
    write_json(subtraction_example(cube, p["n_peaks"], gamma=cube.meta["gamma"]), a.example)
    log.info("%d pixels x %d peaks from %d tiles in %.2f s (%.0f px/s)", ny * nx, p["n_peaks"],
             len(tiles), dt, ny * nx / dt)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
