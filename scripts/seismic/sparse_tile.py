"""Scatter: band-limited voices of consecutive ky tiles (issue 3), interpolated, beside them.

The job takes one or more consecutive tiles of the transform (``sparse.n_tiles`` jobs share the
``transform.n_tiles`` tiles) and writes their voices as one band-limited tile: each voice is
computed alone, so the voices are the same bytes however the tiles are shared out.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, write_json
from ipsw9.seismic.resources import compiled_here
from ipsw9.seismic.sparse import HermitianSpectrum, write_sparse_tile
from ipsw9.seismic.stransform import merge_tile_sidecars


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--full-side", nargs="+", required=True,
                    help="the transform's tile sidecars (.json), consecutive tiles in order")
    ap.add_argument("--full-amp", nargs="+", required=True,
                    help="the transform's tile amplitudes (.npy), in the same order")
    ap.add_argument("--amp", required=True, help="band-limited tile amplitude .npy")
    ap.add_argument("--side", required=True, help="its sidecar (.json beside it)")
    ap.add_argument("--timing", required=True, help="CPU seconds of the coarse voices (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    amp = Path(a.amp)
    if Path(a.side) != amp.with_suffix(".json"):
        raise ValueError(f"{a.side}: the band-limited cube's sidecar is {amp.with_suffix('.json')}")
    if len(a.full_side) != len(a.full_amp):
        raise ValueError(f"{len(a.full_side)} full tile sidecars for {len(a.full_amp)} "
                         "amplitude files")
    sides = [read_json(f) for f in a.full_side]
    for f, d, amp_path in zip(a.full_side, sides, a.full_amp, strict=True):
        if Path(amp_path).name != d["amplitude"]:  # paired by position: check each pair
            raise ValueError(f"{f}: its amplitude file is {d['amplitude']}, not {amp_path}")
    held = [k for k, d in enumerate(sides) if d["shape"][0] > 0]  # surplus tiles are empty
    # merge_tile_sidecars drops the empty tiles itself; with none held, the first's entries.
    side = merge_tile_sidecars(sides, a.full_side) if held else dict(sides[0])
    # Every transform tile of the job, the empty ones too (merge_tile_sidecars lists those it
    # merged).
    prov = {k: v for k, v in (sides[0].get("provenance") or {}).items() if k != "tile"}
    side["provenance"] = {**prov, "tiles": [d.get("provenance", {}).get("tile") for d in sides]}
    full = [np.load(a.full_amp[k], mmap_mode="r") for k in held]
    ky, kx = np.asarray(side["ky_index"], dtype=np.int64), np.asarray(side["kx_index"])
    # The image's spectrum only: the image is not held beside it (its memory at 2048 x 2048).
    res = write_sparse_tile(HermitianSpectrum(np.load(a.image)), amp, ky, kx, full, side["gamma"],
                            n_sd=p["n_sd"])
    timing = {k: res.pop(k) for k in ("cpu_seconds_coarse", "cpu_seconds_interpolation")}
    # The full tiles' sidecar, pointing at these voices: the gather opens them as a cube.
    write_json({**side, "amplitude": amp.name, "phase": None,
                "band_limited": {"n_sd": p["n_sd"], **res}}, a.side)
    write_json({**timing, "numba_compiled": compiled_here()}, a.timing)
    log.info("band-limited tile %s: %s, %s", amp.name, res, timing)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
