"""Seeded synthetic section with its planted truth (layers, boundaries, model parameters)."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import save_npy, write_json
from ipsw9.seismic.data import simulate_seismic


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--layers", required=True)
    ap.add_argument("--boundaries", required=True)
    ap.add_argument("--truth", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    sec = simulate_seismic(p["shape"], seed=p["seed"], snr_db=p["snr_db"],
                           n_units=p["n_units"], wavelet_peak=p["wavelet_peak"])
    save_npy(sec.image.astype("float32"), a.image)
    save_npy(sec.layers, a.layers)
    save_npy(sec.boundaries, a.boundaries)
    write_json(sec.truth, a.truth)
    log.info("synthetic section %s, %d units, boundary pixels %d", sec.image.shape,
             sec.truth["n_units"], int(sec.boundaries.sum()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
