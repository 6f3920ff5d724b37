"""Sections 3.5-3.6: S-transform, band-limited voices, DOST, Gabor and oriented Morlet, scored alike.

Same voice grid, peak picker and layer detector for every transform; the synthetic section's
planted boundaries and planted plane-wave images are the truth.
"""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import save_npy, write_json, write_table
from ipsw9.seismic.compare_transforms import (
    TRANSFORM_SCHEMA,
    TRANSFORM_TIMING_SCHEMA,
    central_window,
    compare_transforms,
    pixel_spectra,
)
from ipsw9.seismic.stransform import voice_grid
from ipsw9.seismic.transforms import TRANSFORMS


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True, help="the synthetic section (section.npy)")
    ap.add_argument("--boundaries", required=True, help="its planted boundaries (.npy)")
    ap.add_argument("--table", required=True, help="transform_comparison.parquet")
    ap.add_argument("--timing", required=True, help="its wall-clock columns (Parquet)")
    ap.add_argument("--spectra", required=True,
                    help="each transform's local spectrum at one pixel, (T, nky, nkx) .npy")
    ap.add_argument("--spectra-meta", required=True, help="their pixel, voices, order (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    truth = np.load(a.boundaries)
    # Every transform's cube is held in memory: a large section is compared on its centre.
    section_shape = list(img.shape)
    window = central_window(img.shape, p["max_shape"])
    if img[window].shape != img.shape:
        log.info("section %s compared on its central %s window", img.shape, img[window].shape)
    img, truth = img[window], truth[window]
    v = p["voices"]
    ky, kx = voice_grid(img.shape, v["ky_max"], v["n_ky"], v["kx_max"], v["n_kx"])
    tp = {"gabor_sigma_f": p["gabor_sigma_f"], "morlet_epsilon": p["morlet_epsilon"],
          "n_sd": p["n_sd"]}
    df = compare_transforms(img, truth, ky, kx, gamma=p["gamma"], n_planted=p["n_planted"],
                            planted_size=p["planted_size"], planted_noise=p["planted_noise"],
                            n_surrogates=p["n_surrogates"], seed=p["seed"],
                            n_peaks=p["n_peaks"], layers=p["layers"], params=tp)
    log.info("comparison:\n%s", df.to_string())
    write_table(df[TRANSFORM_SCHEMA.names], a.table, TRANSFORM_SCHEMA)
    write_table(df[TRANSFORM_TIMING_SCHEMA.names], a.timing, TRANSFORM_TIMING_SCHEMA)

    spectra, pixel = pixel_spectra(img, ky, kx, gamma=p["gamma"], params=tp)
    save_npy(spectra, a.spectra)
    write_json({"transforms": list(TRANSFORMS), "pixel": list(pixel), "shape": list(img.shape),
                "section_shape": section_shape, "window": [[w.start, w.stop] for w in window],
                "ky": [int(k) for k in ky], "kx": [int(k) for k in kx]}, a.spectra_meta)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
