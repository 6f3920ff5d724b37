"""Section 3.2's SNR goal: denoising from local spectra against f-k, wavelet and curvelet
thresholds.

Synthetic sections with known white noise at several SNRs (parameters calibrated on separate
seeds) -> the gain table; the configured section -> each method's denoised section and what it
removed (drawn by experiment_figures_seismic).
"""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, save_npy, write_json, write_table
from ipsw9.seismic.denoise import (
    DENOISE_METHODS,
    DENOISE_SCHEMA,
    denoise_experiment,
    denoise_section,
    denoise_verdict,
    lateral_correlation,
    method_grids,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True, help="the prepared section (image.npy)")
    ap.add_argument("--meta", required=True, help="image.json (synthetic or real)")
    ap.add_argument("--table", required=True, help="denoise.parquet")
    ap.add_argument("--stats", required=True, help="denoise.json")
    ap.add_argument("--denoised", required=True,
                    help="each method's denoised section, (methods, Ny, Nx) float32 .npy")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    opts = {"gamma": p["gamma"], "voices": p["voices"], "n_peaks": p["n_peaks"]}
    shape = tuple(p["shape"])
    seeds = [p["seed"] + i for i in range(p["n_seeds"])]
    cal = [p["seed"] + 1_000_000 + i for i in range(p["n_calibration_seeds"])]
    table, chosen = denoise_experiment(shape, p["snrs"], seeds, cal, method_grids(p),
                                       p["model"], **opts)
    log.info("synthetic experiment: chosen %s", chosen)
    write_table(table, a.table, DENOISE_SCHEMA)

    img = np.load(a.image).astype(float)
    meta = read_json(a.meta)
    denoised, section, sigma = denoise_section(img, chosen, tile=p["tile"], **opts)
    save_npy(denoised, a.denoised)
    write_json({"sigma_hat": sigma, "section_shape": list(img.shape),
                "section_lateral_correlation": lateral_correlation(img),
                "synthetic_section": bool(meta["synthetic"]), "methods": list(DENOISE_METHODS),
                "calibrated": chosen, "section": section, "shape": list(shape),
                "reported_seeds": seeds, "calibration_seeds": cal,
                "verdict": denoise_verdict(table)}, a.stats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
