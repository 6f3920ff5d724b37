"""Section 3.2's SNR goal: denoising from local spectra against f-k, wavelet and curvelet
thresholds, on synthetic sections.

Synthetic sections with known white noise at several SNRs (parameters calibrated on separate
seeds) -> the gain table and the calibrated settings (``--calibration``), which the section's
denoising reads (denoise_tile_seismic, denoise_section_seismic).
"""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import write_json, write_table
from ipsw9.seismic.denoise import (
    DENOISE_METHODS,
    DENOISE_SCHEMA,
    denoise_experiment,
    denoise_verdict,
    method_grids,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--table", required=True, help="denoise.parquet")
    ap.add_argument("--calibration", required=True,
                    help="denoise_calibration.json: each method's calibrated setting, seeds")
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
    write_json({"methods": list(DENOISE_METHODS), "calibrated": chosen, "shape": list(shape),
                "reported_seeds": seeds, "calibration_seeds": cal,
                "verdict": denoise_verdict(table)}, a.calibration)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
