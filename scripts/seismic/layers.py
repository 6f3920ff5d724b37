"""Gather: layer/edge detection against the surrogate tiles' null; scores against planted truth."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import save_npy, write_json
from ipsw9.seismic.layers import layer_test, peak_attributes_from_table, surrogate_maps


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--peaks", required=True)
    ap.add_argument("--nulls", nargs="+", required=True,
                    help="surrogate attribute maps (n, 6, Ny, Nx) from layers_null.py")
    ap.add_argument("--truth", nargs="*", default=[], help="planted boundaries (.npy), if synthetic")
    ap.add_argument("--boundaries", required=True)
    ap.add_argument("--stats", required=True)
    ap.add_argument("--contrast", required=True, help="the chosen features' contrast E (.npy)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    res = layer_test(img, peak_attributes_from_table(a.peaks, img.shape), surrogate_maps(a.nulls),
                     half_window=p["half_window"], lateral=p["lateral"], lags=p["lags"],
                     alpha=p["alpha"], correction=p["correction"], features=p["features"],
                     truth=np.load(a.truth[0]) if a.truth else None, tolerance=p["tolerance"])
    save_npy(res.boundaries, a.boundaries)
    save_npy(res.contrast.astype(np.float32), a.contrast)
    write_json(res.stats(), a.stats)
    log.info("%d surrogates from %d tiles\n%s", res.n_surrogates, len(a.nulls),
             res.summary_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
