"""One scatter job: the S-transform voices of one ky tile, streamed to a float32 .npy cube."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json
from ipsw9.seismic.stransform import split_voices, voice_grid, write_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--tile", type=int, required=True)
    ap.add_argument("--amp", required=True, help="tile amplitude .npy")
    ap.add_argument("--side", required=True, help="its sidecar (.json beside it)")
    ap.add_argument("--phase", nargs="*", default=[], help="tile phase .npy (if phase)")
    ap.add_argument("--timing", required=True, help="batch size and CPU seconds (JSON)")
    ap.add_argument("--threads", type=int, required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    amp = Path(a.amp)
    if Path(a.side) != amp.with_suffix(".json") or (
            a.phase and Path(a.phase[0]) != amp.with_name(amp.stem + ".phase.npy")):
        raise ValueError(f"{a.side} / {a.phase}: the cube writes <stem>.json and "
                         f"<stem>.phase.npy beside {amp}")
    img = np.load(a.image)
    meta = read_json(a.meta)
    ky, kx = voice_grid(img.shape, p["ky_max"], p["n_ky"], p["kx_max"], p["n_kx"])
    tiles = split_voices(ky.size, p["n_tiles"])
    sel = tiles[a.tile]  # empty when there are more tiles than ky voices (gather skips it)
    side = write_cube(img, amp, ky[sel], kx, gamma=p["gamma"], memory_mb=p["memory_mb"],
                      phase=p["phase"], sample_interval=meta["sample_interval"],
                      trace_spacing=meta["trace_spacing"], sample_unit=meta["sample_unit"],
                      workers=a.threads,
                      meta={"image": a.image, "tile": a.tile, "n_tiles": len(tiles)},
                      y_start=meta["y_start"], x_start=meta["x_start"], timing_path=a.timing)
    log.info("tile %d: %d x %d voices, batch %d", a.tile, sel.size, kx.size,
             side["timing"]["voices_per_batch"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
