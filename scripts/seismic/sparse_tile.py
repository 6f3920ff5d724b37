"""Scatter: band-limited voices of one ky tile (issue 3), interpolated, beside the full tile."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, write_json
from ipsw9.seismic.resources import compiled_here
from ipsw9.seismic.sparse import write_sparse_tile


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--full-side", required=True, help="the transform's tile sidecar (.json)")
    ap.add_argument("--full-amp", required=True, help="the transform's tile amplitude (.npy)")
    ap.add_argument("--amp", required=True, help="band-limited tile amplitude .npy")
    ap.add_argument("--side", required=True, help="its sidecar (.json beside it)")
    ap.add_argument("--timing", required=True, help="CPU seconds of the coarse voices (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    amp = Path(a.amp)
    if Path(a.side) != amp.with_suffix(".json"):
        raise ValueError(f"{a.side}: the band-limited cube's sidecar is {amp.with_suffix('.json')}")
    img = np.load(a.image).astype(float)
    side = read_json(a.full_side)
    full = np.load(a.full_amp, mmap_mode="r")
    ky, kx = np.asarray(side["ky_index"], dtype=np.int64), np.asarray(side["kx_index"])
    res = write_sparse_tile(img, amp, ky, kx, full, side["gamma"], n_sd=p["n_sd"])
    timing = {k: res.pop(k) for k in ("cpu_seconds_coarse", "cpu_seconds_interpolation")}
    # The full tile's sidecar, pointing at these voices: the gather opens them as a cube.
    write_json({**side, "amplitude": amp.name, "phase": None,
                "band_limited": {"n_sd": p["n_sd"], **res}}, a.side)
    write_json({**timing, "numba_compiled": compiled_here()}, a.timing)
    log.info("band-limited tile %s: %s, %s", amp.name, res, timing)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
