"""Gather: every denoiser on the configured section at its calibrated setting -> each method's
denoised section and what it removed (drawn by experiment_figures_seismic).

The S-transform denoisers' windows come from the scatter (``--tiles``, denoise_tile_seismic,
in part order) and are blended here; the f-k, wavelet and curvelet baselines run on the whole
section.  ``denoise.json`` holds the experiment's calibration (``--calibration``) and the
section's statistics.
"""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, save_npy, write_json
from ipsw9.seismic.denoise import denoise_section, lateral_correlation


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    params_arg(ap)
    ap.add_argument("--image", required=True, help="the prepared section (image.npy)")
    ap.add_argument("--meta", required=True, help="image.json (synthetic or real)")
    ap.add_argument("--calibration", required=True, help="denoise_calibration.json")
    ap.add_argument("--tiles", nargs="+", required=True,
                    help="every part's denoised windows (denoise_tile_seismic), in part order")
    ap.add_argument("--stats", required=True, help="denoise.json")
    ap.add_argument("--denoised", required=True,
                    help="each method's denoised section, (methods, Ny, Nx) float32 .npy")
    a = ap.parse_args(argv)
    configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    meta, cal = read_json(a.meta), read_json(a.calibration)
    # (a part may hold no window; the one-window section's window is the section's shape)
    st_tiles = np.concatenate([t for t in map(np.load, a.tiles) if len(t)])
    denoised, section, sigma = denoise_section(
        img, cal["calibrated"], tile=p["tile"], gamma=p["gamma"], voices=p["voices"],
        n_peaks=p["n_peaks"], methods=cal["methods"], st_tiles=st_tiles)
    save_npy(denoised, a.denoised)
    write_json({"sigma_hat": sigma, "section_shape": list(img.shape),
                "section_lateral_correlation": lateral_correlation(img),
                "synthetic_section": bool(meta["synthetic"]), "methods": cal["methods"],
                "calibrated": cal["calibrated"], "section": section, "shape": cal["shape"],
                "reported_seeds": cal["reported_seeds"],
                "calibration_seeds": cal["calibration_seeds"], "verdict": cal["verdict"]},
               a.stats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
