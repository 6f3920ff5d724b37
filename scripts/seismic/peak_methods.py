"""Section 3.4's comparison: the five peak methods (+ the appendix's) on planted spectra."""

from __future__ import annotations

import argparse

import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import atomic_path, write_table
from ipsw9.overview import table_page
from ipsw9.seismic.appendix import score_literal
from ipsw9.seismic.peak_methods import PEAK_METHODS_SCHEMA, PEAK_TIMING_SCHEMA, compare_methods
from ipsw9.seismic.stransform import open_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--cube", required=True, help="cube index (for its voice grid and gamma)")
    ap.add_argument("--n-peaks", type=int, required=True, help="peaks per spectrum (seismic.peaks)")
    ap.add_argument("--table", required=True, help="the scores (Parquet)")
    ap.add_argument("--timing", required=True, help="us_per_pixel of each method (Parquet)")
    ap.add_argument("--html", required=True, help="the scores and costs as an HTML table page")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    cube = open_cube(a.cube)
    ky, kx = cube.ky_cps, cube.kx_cps
    common = {"n_peaks": a.n_peaks, "gamma": cube.meta["gamma"], "seed": p["seed"],
              "noise": p["noise"]}
    df = compare_methods(p["n_spectra"], ky, kx, n_lsq=p["n_lsq"], **common)
    # the appendix's MATLAB as printed, beside the corrected pick_gaus1 (same planted spectra)
    literal = score_literal(p["n_spectra"], ky, kx, **common)
    df = pd.concat([df, pd.DataFrame([literal])], ignore_index=True)
    # Wall-clock costs go to their own table, so the scores' table is identical between runs.
    write_table(df[PEAK_METHODS_SCHEMA.names], a.table, PEAK_METHODS_SCHEMA)
    write_table(df[PEAK_TIMING_SCHEMA.names], a.timing, PEAK_TIMING_SCHEMA)
    log.info("\n%s", df.to_string())
    with atomic_path(a.html) as tmp:
        tmp.write_text(table_page(
            df, "Peak methods on planted local spectra (section 3.4)",
            note=f"{p['n_spectra']} planted spectra (least squares: the first {p['n_lsq']}); "
                 "recovery rates with Wilson 95 % intervals, position errors in cycles/sample, "
                 "us_per_pixel: microseconds per local spectrum on this run's machine."))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
