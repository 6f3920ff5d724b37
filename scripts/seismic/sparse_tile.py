"""Scatter: band-limited voices of one ky tile (issue 3), interpolated, beside the full tile."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import write_json
from ipsw9.seismic.sparse import write_sparse_tile


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--full", required=True, help="the transform's tile sidecar (.json)")
    ap.add_argument("--out", required=True, help="band-limited tile amplitude .npy")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    full_side = Path(a.full)
    side = json.loads(full_side.read_text())
    out = Path(a.out)
    full = np.load(full_side.parent / side["amplitude"], mmap_mode="r")
    ky, kx = np.asarray(side["ky_index"], dtype=np.int64), np.asarray(side["kx_index"])
    res = write_sparse_tile(img, out, ky, kx, full, side["gamma"], n_sd=p.get("n_sd", 5.0))
    # The full tile's sidecar, pointing at these voices: the gather opens them as a cube.
    doc = {**side, "amplitude": out.name, "phase": None, "band_limited": {
        "n_sd": p.get("n_sd", 5.0), **res,
        "cpu_seconds_full_compute": side.get("cpu_seconds_compute")}}
    write_json(doc, out.with_suffix(".json"))
    log.info("band-limited tile %s: %s", out.name, res)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
